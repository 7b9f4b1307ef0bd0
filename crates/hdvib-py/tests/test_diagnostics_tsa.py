"""hdvib.tsa and the gear metrics of hdvib.indicators(..., shaft=...) (docs/model.md §17.1-17.2):
literature oracles (FM4 of Gaussian noise is 3), the split of the orders, the errors, and the
command line's JSON (`hdvib tsa --json`, `hdvib indicators --shaft --json`) as the oracle of
the binding."""

import json
import math

import numpy as np
import pytest

import hdvib
from conftest import load_json, plain

FS = 20_000.0  # Hz
SPEED = 10.0  # rev/s of the wave generator: 600 rpm
RPM = 60.0 * SPEED


def constant_speed_angle(n, fs=FS, speed=SPEED):
    """The input shaft's angle at n samples, rad, from 0."""
    return 2.0 * math.pi * speed * np.arange(n) / fs


def test_fm4_of_gaussian_noise_at_a_constant_speed_is_3():
    # Each record: 1 s of unit Gaussian noise at 600 rpm, so the TSA averages 9 or so whole
    # revolutions of P = fs / (1.2 * 10 rev/s) = 1664 points (a multiple of 4). FM4 is the
    # kurtosis of one revolution of the difference signal; for N independent Gaussian points
    # its standard error is sqrt(24 / N) = 0.12 at N = 1664 (its bias, -6/N, is 0.004). The
    # points of the TSA are not quite independent (the resampling's transition band above 0.4 P
    # orders), so the oracle is the seeds' own spread: the mean of M = 24 records must be 3
    # within 3 of its standard errors s / sqrt(M), and s must be the size sqrt(24 / N) predicts.
    m = 24
    fm4 = []
    for seed in range(m):
        x = np.random.default_rng(seed).standard_normal(int(FS))
        r = hdvib.indicators(x, FS, shaft="wave", angle=constant_speed_angle(len(x)))
        assert r["tsa"]["points_per_rev"] == 1664
        assert r["tsa"]["revolutions"] >= 8
        fm4.append(r["fm4"])
    fm4 = np.array(fm4)
    s = fm4.std(ddof=1)
    se = s / math.sqrt(m)
    assert abs(fm4.mean() - 3.0) < 3.0 * se, (fm4.mean(), se)
    predicted = math.sqrt(24.0 / 1664)
    assert 0.5 * predicted < s < 2.0 * predicted, (s, predicted)


def test_a_tone_at_a_regular_order_is_in_regular_and_not_in_residual():
    # Order 6 of the wave generator is the third harmonic of the strain wave's carrier (order 2):
    # regular. Order 7 is not regular (a first-order sideband of it: in the residual, not the
    # difference). Exact tones, so the only error is the resampling's (1e-6 ripple).
    n = int(2 * FS)
    theta = constant_speed_angle(n)
    x = 0.3 + np.cos(6 * theta) + 0.5 * np.sin(7 * theta)
    t = hdvib.tsa(x, FS, "wave", angle=theta)
    p = t["points_per_rev"]
    phi = t["angle_rad"]
    assert len(phi) == p and phi[1] == pytest.approx(2 * math.pi / p)
    for key in ("tsa", "standard_error", "regular", "residual", "difference"):
        assert t[key].shape == (p,) and t[key].dtype == np.float64
    assert 6 in t["regular_orders"] and 7 not in t["regular_orders"]
    assert 7 in t["sideband_orders"]
    np.testing.assert_allclose(t["regular"], np.cos(6 * phi), atol=1e-5)
    np.testing.assert_allclose(t["residual"], 0.5 * np.sin(7 * phi), atol=1e-5)
    np.testing.assert_allclose(t["difference"], 0.0, atol=1e-5)
    # TSA - mean = regular + residual, to round-off.
    np.testing.assert_allclose(
        t["tsa"] - t["tsa"].mean(), t["regular"] + t["residual"], rtol=0, atol=1e-12
    )
    assert t["revolutions"] >= 18 and t["shaft"] == "wave"
    # rpm= gives the same average as the angle it stands for.
    r = hdvib.tsa(x, FS, "wave", rpm=RPM)
    np.testing.assert_allclose(r["tsa"], t["tsa"], rtol=0, atol=1e-12)


def test_errors_name_the_problem():
    x = np.random.default_rng(1).standard_normal(int(FS))
    with pytest.raises(hdvib.OptionError, match="flexspline is the drive's fixed part"):
        hdvib.tsa(x, FS, "flexspline", rpm=RPM)
    with pytest.raises(hdvib.OptionError, match="circular spline is the drive's fixed part"):
        hdvib.tsa(x, FS, "circular", rpm=RPM, fixed="circular-spline")
    with pytest.raises(hdvib.SignalError, match=r"fewer than the 1000 asked for"):
        hdvib.tsa(x, FS, "wave", rpm=RPM, revolutions=1000)
    with pytest.raises(hdvib.SignalError, match="revolutions of the wave generator"):
        hdvib.tsa(x, FS, "wave", rpm=RPM, revolutions=1000)
    with pytest.raises(hdvib.OptionError, match=r"revolutions = 1: .*at least 2"):
        hdvib.tsa(x, FS, "wave", rpm=RPM, revolutions=1)
    with pytest.raises(hdvib.OptionError, match=r"points_per_rev = 4"):
        hdvib.tsa(x, FS, "wave", rpm=RPM, points_per_rev=4)
    with pytest.raises(hdvib.OptionError, match=r'shaft "carrier"'):
        hdvib.tsa(x, FS, "carrier", rpm=RPM)
    with pytest.raises(hdvib.OptionError, match="give the input shaft's angle"):
        hdvib.tsa(x, FS, "wave")
    with pytest.raises(hdvib.OptionError, match="only with shaft="):
        hdvib.indicators(x, FS, history=[])
    with pytest.raises(hdvib.OptionError, match="history"):
        hdvib.indicators(x, FS, rpm=RPM, shaft="wave", history=[np.zeros(16) + 1.0])
    # Every one is an HdvibError and a ValueError.
    with pytest.raises(ValueError):
        hdvib.tsa(x, FS, "output", rpm=RPM, revolutions=2)


def write_npy(path, x):
    np.save(path, np.asarray(x, dtype=np.float64))
    return path


def test_tsa_and_gear_metrics_match_the_command_line(cli, tmp_path):
    # Three records of the same "run": a tone at orders 2 and 200 with noise, a growing
    # impulse once per revolution (a local fault) in the later ones.
    n = int(1.2 * FS)
    theta = constant_speed_angle(n)
    records = []
    for k in range(3):
        rng = np.random.default_rng(10 + k)
        x = np.cos(2 * theta) + 0.2 * np.cos(200 * theta + 0.1) + 0.05 * rng.standard_normal(n)
        x += 0.5 * k * np.exp(-(((theta % (2 * math.pi)) - 1.0) ** 2) / 1e-3)
        records.append(write_npy(tmp_path / f"r{k}.npy", x))

    # hdvib tsa --json and --out on each record against hdvib.tsa.
    results = []
    for k, path in enumerate(records):
        out = tmp_path / f"tsa{k}"
        cli("tsa", path, "--fs", FS, "--rpm", RPM, "--shaft", "wave", "--out", out)
        printed = cli("tsa", path, "--fs", FS, "--rpm", RPM, "--shaft", "wave", "--json").stdout
        want = json.loads(printed)
        assert want == load_json(out / "tsa.json")
        got = hdvib.tsa(np.load(path), FS, "wave", rpm=RPM)
        assert set(got) == set(want) | {"angle_rad"}
        got_plain = plain({k: v for k, v in got.items() if k != "angle_rad"})
        assert got_plain == want
        results.append(got)

    # hdvib indicators --shaft --json with --history, against hdvib.indicators(shaft=...)
    # (--teeth as the binding's default: the command line matches the carriers only with it).
    want = json.loads(
        cli(
            "indicators", records[2], "--fs", FS, "--rpm", RPM, "--teeth", "200,202",
            "--shaft", "wave",
            "--history", tmp_path / "tsa0", "--history", tmp_path / "tsa1", "--json",
        ).stdout
    )
    got = hdvib.indicators(
        np.load(records[2]), FS, rpm=RPM, shaft="wave", history=results[:2]
    )
    assert plain(got) == want
    keys = ["fm0", "fm4", "m6a", "m8a", "na4", "nb4", "er", "sideband_index",
            "sideband_level_factor"]
    for key in keys:
        assert key in got
    assert got["tsa"]["records"] == 3
    # A history given as the averages themselves gives the same.
    again = hdvib.indicators(
        np.load(records[2]), FS, rpm=RPM, shaft="wave", history=[r["tsa"] for r in results[:2]]
    )
    assert plain(again) == want
    # NA4 over the run rises with the fault; without history it is the record's own.
    alone = hdvib.indicators(np.load(records[2]), FS, rpm=RPM, shaft="wave")
    assert alone["tsa"]["records"] == 1
    assert got["na4"] > alone["na4"]
