"""read, features, analyze, spectrum, modes, theory, stiffness against the CLI and closed forms."""

import json
import wave

import numpy as np
import pytest

import hdvib
from conftest import load_json, plain


@pytest.fixture(scope="module")
def run2(tmp_path_factory, cli):
    """A three-period run written by the CLI (long enough to resolve fc, even at an estimated speed)."""
    d = tmp_path_factory.mktemp("run2") / "run"
    cli("simulate", "--set", "simulation.periods=3", "--channels", "yf.acc,xf.acc", "--out", d)
    return d


def test_read_every_format(tmp_path, run2):
    x, fs = hdvib.read(run2)
    assert fs == 51200.0 and np.array_equal(x, np.load(run2 / "response.npy")[:, 0])
    x2, _ = hdvib.read(run2 / "run.json", channel="xf.acc")
    assert np.array_equal(x2, np.load(run2 / "response.npy")[:, 1])
    a = np.arange(12.0).reshape(6, 2)
    np.save(tmp_path / "a.npy", a)
    x, fs = hdvib.read(tmp_path / "a.npy", channel=1, fs=10)
    assert np.array_equal(x, a[:, 1]) and fs == 10.0
    (tmp_path / "s.csv").write_text("time,u,v\n0,1,5\n0.5,2,6\n1,3,7\n")
    x, fs = hdvib.read(tmp_path / "s.csv", channel="v")
    assert x.tolist() == [5.0, 6.0, 7.0] and fs == 2.0
    with wave.open(str(tmp_path / "s.wav"), "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(8000)
        w.writeframes(np.array([0, 16384, -32768], dtype="<i2").tobytes())
    x, fs = hdvib.read(tmp_path / "s.wav")
    assert x.tolist() == [0.0, 0.5, -1.0] and fs == 8000.0


def test_read_scales_as_the_cli_flags(tmp_path, cli, cli_error):
    """scale/full_scale/sensitivity do what --scale/--full-scale/--sensitivity do, and an int24
    WAV that hdvib wrote reads back in m/s^2 (the run's own sensor.acc) by its run.json."""
    with wave.open(str(tmp_path / "s.wav"), "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(8000)
        w.writeframes(np.array([0, 16384, -32768, 100], dtype="<i2").tobytes())
    x, _ = hdvib.read(tmp_path / "s.wav", scale=0.5)
    assert x.tolist() == [0.0, 8192.0, -16384.0, 50.0]
    x, _ = hdvib.read(tmp_path / "s.wav", full_scale=10.0, sensitivity="100mV/g")
    assert np.allclose(x, np.array([0.0, 0.5, -1.0, 100 / 32768]) * 100.0, rtol=1e-12, atol=0)
    np.save(tmp_path / "v.npy", np.array([1.0, -2.0]))
    x, _ = hdvib.read(tmp_path / "v.npy", fs=10.0, scale=3.0, sensitivity=0.5)
    assert x.tolist() == [6.0, -12.0]
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(hdvib.SignalError, match="--scale"):
            hdvib.read(tmp_path / "v.npy", fs=10.0, scale=bad)
    with pytest.raises(hdvib.SignalError) as e:
        hdvib.read(tmp_path / "v.npy", fs=10.0, full_scale=2.0)
    assert str(e.value) == cli_error("spectrum", tmp_path / "v.npy", "--fs", "10", "--full-scale", "2", "--out", tmp_path / "o")
    run = tmp_path / "sensor"
    cli("simulate", "--set", "simulation.duration=0.1", "--channels", "sensor.acc", "--wav", "sensor.acc", "-q", "--out", run)
    from_wav, _ = hdvib.read(run / "sensor.acc.wav")
    from_npy, _ = hdvib.read(run, channel="sensor.acc")
    assert np.abs(from_npy).max() > 0
    assert np.allclose(from_wav, from_npy, rtol=0, atol=1e-12 * np.abs(from_npy).max())


def test_read_errors_are_the_cli_messages(tmp_path, cli_error):
    with pytest.raises(hdvib.SignalError) as e:
        hdvib.read(tmp_path / "missing.npy", fs=1.0)
    assert str(e.value) == cli_error("spectrum", tmp_path / "missing.npy", "--fs", "1", "--out", tmp_path / "o")
    np.save(tmp_path / "a.npy", np.arange(4.0))
    with pytest.raises(hdvib.SignalError) as e:
        hdvib.read(tmp_path / "a.npy")
    assert str(e.value) == cli_error("spectrum", tmp_path / "a.npy", "--out", tmp_path / "o")


def test_fault_families_equal_the_cli_s(cli, tmp_path):
    orbit = {"ball_diameter": 0.00476, "pitch_diameter": 0.0548, "contact_angle": 0.0}
    faults = [{"kind": "bearing", "location": "outer_race", "depth": 1e-7},
              {"kind": "tooth", "part": "circular_spline", "stiffness_loss": 0.2}]
    config = hdvib.Config.preset("exp1").set("rollers.orbit", orbit).set("faults", faults)
    toml = tmp_path / "faults.toml"
    toml.write_text(config.to_toml())
    expected = json.loads(cli("features", "--rpm", "3000", "--teeth", "200,202", "--faults", str(toml),
                              "--fault-harmonics", "2", "--json").stdout)
    got = hdvib.features(rpm=3000, faults=config, fault_harmonics=2)
    assert plain(got) == expected
    bpfo = [l for l in got["lines"] if l["family"] == "BPFO" and l["n"] == 1 and l["k"] == 0]
    # 21 balls, the cage at fn (1 - d/D)/2 with the outer race still.
    assert bpfo and bpfo[0]["hz"] == pytest.approx(21 * 50 * (1 - 0.00476 / 0.0548) / 2, rel=1e-12)
    assert any(l["family"] == "tooth" and l["hz"] == pytest.approx(2 * (50 - 100 / 202)) for l in got["lines"])


def _bearing_fault(location, key, value):
    """exp1 with a 0.1 um bearing defect at `location` and the rollers' orbit, `key` set to `value`."""
    orbit = {"ball_diameter": 0.00476, "pitch_diameter": 0.0548, "contact_angle": 0.0}
    return (hdvib.Config.preset("exp1").set("rollers.orbit", orbit)
            .set("faults", [{"kind": "bearing", "location": location, "depth": 1e-7}])
            .set(key, value))


def test_analyze_with_faults_equals_the_cli_s(cli, tmp_path):
    config = _bearing_fault("outer_race", "simulation.periods", 2)
    x = hdvib.simulate(config, channels=["yf.acc"])["yf.acc"]
    a = hdvib.analyze(x, 51200.0, rpm=3000, faults=config)
    assert any(m["family"] == "BPFO" for m in a["matched"])
    assert a["energy_share"]["faults"] > 0
    np.save(tmp_path / "outer.npy", x)
    toml = tmp_path / "faults.toml"
    toml.write_text(config.to_toml())
    expected = json.loads(cli("analyze", tmp_path / "outer.npy", "--fs", "51200", "--teeth", "200,202", "--rpm", "3000",
                              "--faults", str(toml), "--json").stdout)
    expected["amplitude_unit"] = None
    assert plain(a) == expected


def test_features_equal_the_cli_json(cli):
    for args, kwargs in [
        (["--rpm", "3000", "--teeth", "200,202"], dict(rpm=3000)),
        (
            ["--rpm", "4000", "--teeth", "100,102", "--orders", "14", "--sidebands", "6", "--fixed", "circular-spline"],
            dict(rpm=4000, teeth=(100, 102), orders=14, sidebands=6, fixed="circular-spline"),
        ),
    ]:
        expected = json.loads(cli("features", *args, "--json").stdout)
        got = hdvib.features(**kwargs)
        assert plain(got) == expected
    f = hdvib.features(rpm=3000)
    assert f["fn"] == 50.0 and f["mesh_hz"] == pytest.approx(50.0 * 200)
    with pytest.raises(hdvib.OptionError, match="teeth"):
        hdvib.features(rpm=3000, teeth=(202, 200))
    with pytest.raises(hdvib.OptionError, match="rpm = -1: must be a positive number"):
        hdvib.features(rpm=-1)


def test_spectrum_of_a_sinusoid_reads_its_amplitude():
    fs, n, f0, a = 1024.0, 8192, 100.0, 2.5
    t = np.arange(n) / fs
    for window in ["hann", "flat-top", "rectangular"]:
        s = hdvib.spectrum(a * np.sin(2 * np.pi * f0 * t) + 0.3, fs, window=window)
        assert s["frequency_step"] == fs / n
        k = int(np.argmax(s["amplitude"]))
        assert s["frequency_hz"][k] == f0
        assert s["amplitude"][k] == pytest.approx(a, rel=1e-9)
        p = s["peaks"]
        assert isinstance(p["frequency_hz"], np.ndarray) and p["frequency_hz"].dtype == np.float64
        j = int(np.argmax(p["amplitude"]))
        assert p["frequency_hz"][j] == pytest.approx(f0, abs=1e-6)
        assert p["amplitude"][j] == pytest.approx(a, rel=1e-6)
    w = hdvib.spectrum(a * np.sin(2 * np.pi * f0 * t), fs, welch=1024)
    assert w["frequency_step"] == 1.0


def test_spectrum_equals_the_cli_files(run2, cli, tmp_path):
    cli("spectrum", run2, "--out", tmp_path / "s")
    x, fs = hdvib.read(run2)
    s = hdvib.spectrum(x, fs)
    ref = np.load(tmp_path / "s" / "spectrum.npy")
    assert np.array_equal(s["frequency_hz"], ref[:, 0]) and np.array_equal(s["amplitude"], ref[:, 1])
    table = np.genfromtxt(tmp_path / "s" / "peaks.csv", delimiter=",", names=True)
    assert np.array_equal(s["peaks"]["frequency_hz"], table["frequency_hz"])
    assert np.array_equal(s["peaks"]["amplitude"], table["amplitude"])
    assert np.allclose(s["peaks"]["prominence_db"], table["prominence_db"], atol=0.006)


def test_spectrum_errors(cli_error, tmp_path):
    x = np.sin(np.arange(100.0))
    with pytest.raises(hdvib.OptionError) as e:
        hdvib.spectrum(x, 100.0, window="kaiser")
    np.save(tmp_path / "x.npy", x)
    assert "--" + str(e.value) == cli_error("spectrum", tmp_path / "x.npy", "--fs", "100", "--window", "kaiser", "--out", tmp_path / "o")
    with pytest.raises(hdvib.SignalError, match="welch = 1000: longer than the record of 100 samples"):
        hdvib.spectrum(x, 100.0, welch=1000)
    with pytest.raises(hdvib.SignalError, match="not finite"):
        hdvib.spectrum([1.0, np.nan, 2.0, 3.0], 100.0)
    with pytest.raises(hdvib.SignalError, match="1-D"):
        hdvib.spectrum(np.zeros((4, 4)), 100.0)


def test_analyze_equals_the_cli_json(run2, cli):
    x, fs = hdvib.read(run2)
    expected = json.loads(cli("analyze", run2, "--teeth", "200,202", "--rpm", "3000", "--json").stdout)
    got = hdvib.analyze(x, fs, teeth=(200, 202), rpm=3000, unit="m/s^2")
    assert plain(got) == expected
    assert got["matched"][0]["family"] in {"C0", "C-", "C+", "odd", "fc", "mesh"}
    expected = json.loads(
        cli("analyze", run2, "--teeth", "200,202", "--estimate-speed", "--rpm-near", "3000", "--json").stdout
    )
    got = hdvib.analyze(x, fs, teeth=(200, 202), estimate_speed=True, rpm_near=3000, unit="m/s^2")
    assert plain(got) == expected and got["speed_estimated"]


def test_analyze_errors(run2, cli_error):
    x, fs = hdvib.read(run2)
    with pytest.raises(hdvib.OptionError, match="give rpm, or estimate_speed=True"):
        hdvib.analyze(x, fs)
    with pytest.raises(hdvib.OptionError, match="not both"):
        hdvib.analyze(x, fs, rpm=3000, estimate_speed=True)
    with pytest.raises(hdvib.OptionError) as e:
        hdvib.analyze(x, fs, estimate_speed=True, rpm_near=-5)
    assert "--rpm-near " + str(e.value).split(" = ", 1)[1] == cli_error(
        "analyze", run2, "--teeth", "200,202", "--estimate-speed", "--rpm-near=-5"
    )
    with pytest.raises(hdvib.SignalError) as e:
        hdvib.analyze(x[:1000], fs, rpm=3000)
    # Refused only when not even the orders of fn are resolved, saying what would be.
    assert "not even the orders of fn" in str(e.value) and "4.04 s every line" in str(e.value)
    # A 2 s record (half of what the fc sidebands need) is analysed, with its clusters.
    short = hdvib.analyze(x[: int(2 * fs)], fs, rpm=3000)
    assert short["resolution"]["full_resolution_s"] == pytest.approx(4.04)
    assert any("4.04 s" in w for w in short["warnings"])
    assert all(m["evidence"]["error_sigmas"] ** 2 <= 16.0 for m in short["matched"])


def test_spectrum_flags_a_peak_of_two_unresolved_lines():
    # The README's one-period case: 99.505 Hz and 100 Hz on 2.02 s read as one peak.
    fs = 5120.0
    t = np.arange(int(2.02 * fs)) / fs
    x = 2.63e-4 * np.sin(2 * np.pi * 99.505 * t) + 2.24e-4 * np.cos(2 * np.pi * 100.0 * t + 0.4)
    p = hdvib.spectrum(x, fs)["peaks"]
    (i,) = [i for i, f in enumerate(p["frequency_hz"]) if abs(f - 99.75) < 0.5]
    assert p["wider_than_one_line"][i] and p["width_bins"][i] > 2.2
    one = hdvib.spectrum(np.sin(2 * np.pi * 100.3 * t), fs)["peaks"]
    assert not any(one["wider_than_one_line"])


@pytest.fixture(scope="module")
def cli_outputs(tmp_path_factory, cli):
    d = tmp_path_factory.mktemp("cli")
    cli("modes", "--preset", "exp2", "--out", d / "modes", "-q")
    cli("theory", "--preset", "exp2", "--out", d / "theory")
    cli("theory", "--preset", "exp2", "--direction", "x", "--out", d / "theoryx")
    cli("stiffness", "--preset", "exp2", "--out", d / "stiffness")
    return d


def test_modes_equal_modes_json(cli_outputs, cli):
    cfg = hdvib.Config.preset("exp2")
    m = hdvib.modes(cfg)
    assert plain(m) == load_json(cli_outputs / "modes" / "modes.json")
    assert plain(m) == json.loads(cli("modes", "--preset", "exp2", "--json").stdout)
    # The conversion rule: rectangular number arrays are 2-D numpy arrays.
    a = m["stiffness_over_mass"]
    assert isinstance(a, np.ndarray) and a.shape == (9, 9) and a.dtype == np.float64
    assert m["modes"][0]["shape"].shape == (9, 2) and isinstance(m["dof_names"], list)
    assert np.all(np.diff([mode["natural_hz"] for mode in m["modes"]]) >= 0)


def test_theory_equals_theory_json(cli_outputs):
    cfg = hdvib.Config.preset("exp2")
    t = hdvib.theory(cfg)
    assert plain(t) == load_json(cli_outputs / "theory" / "theory.json")
    assert plain(hdvib.theory(cfg, direction="x")) == load_json(cli_outputs / "theoryx" / "theory.json")
    assert t["fn"] == pytest.approx(4000 / 60) and "kwfy" in t["spectra"]
    with pytest.raises(hdvib.OptionError):
        hdvib.theory(cfg, direction="z")


def test_stiffness_equals_stiffness_json(cli_outputs):
    s = hdvib.stiffness(hdvib.Config.preset("exp2"))
    assert plain(s) == load_json(cli_outputs / "stiffness" / "stiffness.json")
    assert s["mesh"]["stiffness"] > 0


def test_errors_form_a_hierarchy():
    assert issubclass(hdvib.ConfigError, hdvib.HdvibError) and issubclass(hdvib.ConfigError, ValueError)
    assert issubclass(hdvib.SignalError, ValueError) and issubclass(hdvib.OptionError, ValueError)
    assert issubclass(hdvib.SimulationError, RuntimeError)
    assert issubclass(hdvib.OutputError, OSError)


def _am(fs=20000.0, seconds=10.0):
    """(1 + 0.3 cos 2π 100 t + 0.1 cos 2π fc t) cos 2π 6000 t, fc = 100/202 Hz (2 fn and fc of
    the 200/202 drive at 3000 rpm)."""
    t = np.arange(int(seconds * fs)) / fs
    fc = 100.0 / 202.0
    return (1 + 0.3 * np.cos(2 * np.pi * 100 * t) + 0.1 * np.cos(2 * np.pi * fc * t)) * np.cos(
        2 * np.pi * 6000 * t
    )


def test_envelope_recovers_the_modulation_and_equals_the_cli_json(cli, tmp_path):
    fs, x = 20000.0, _am()
    e = hdvib.envelope(x, fs, band=(5000, 7000))
    assert e["band"].tolist() == [5000.0, 7000.0] and e["matched"] == [] and e["kurtogram"] is None
    top = e["peaks"][0]
    assert top["hz"] == pytest.approx(100.0, abs=1e-3) and top["amplitude"] == pytest.approx(0.3, rel=1e-3)
    amplitudes = [p["amplitude"] for p in e["peaks"]]
    assert amplitudes == sorted(amplitudes, reverse=True)
    assert e["frequency_hz"].shape == e["amplitude"].shape
    k = int(np.argmax(e["amplitude"]))
    assert e["frequency_hz"][k] == 100.0

    m = hdvib.envelope(x, fs, band=(5000, 7000), rpm=3000)
    np.save(tmp_path / "am.npy", x)
    expected = json.loads(
        cli("envelope", tmp_path / "am.npy", "--fs", "20000", "--band", "5000:7000", "--teeth", "200,202", "--rpm", "3000", "--json").stdout
    )
    got = plain(m)
    for key in ["frequency_hz", "amplitude", "kurtogram"]:
        got.pop(key)
    expected["amplitude_unit"] = None
    assert got == expected
    names = {(r["family"], r["n"], r["k"]) for r in m["matched"]}
    assert ("C0", 2, 0) in names and ("fc", 1, 0) in names


def test_an_inner_race_defect_s_envelope_names_bpfi_as_the_cli_does(cli, tmp_path):
    config = _bearing_fault("inner_race", "simulation.duration", 0.6)
    x = hdvib.simulate(config, channels=["sensor.acc"])["sensor.acc"]
    e = hdvib.envelope(x, 51200.0, auto=True, rpm=3000, faults=config)
    # The finest kurtogram bands pass BPFI (570.6 Hz) with its sidebands: level 3, 3.2 kHz.
    finest = e["kurtogram"]["levels"][-1]
    assert finest["bands"] == 8 and finest["band_width_hz"] == pytest.approx(3200.0)
    top = e["peaks"][0]["hz"]
    named = [m for m in e["matched"] if m["measured_hz"] == top]
    assert [(m["family"], m["n"], m["k"]) for m in named] == [("BPFI", 1, 0)]
    np.save(tmp_path / "inner.npy", x)
    toml = tmp_path / "faults.toml"
    toml.write_text(config.to_toml())
    expected = json.loads(cli("envelope", tmp_path / "inner.npy", "--fs", "51200", "--auto", "--teeth", "200,202",
                              "--rpm", "3000", "--faults", str(toml), "--json").stdout)
    got = plain(e)
    for key in ["frequency_hz", "amplitude", "kurtogram"]:
        got.pop(key)
    expected["amplitude_unit"] = None
    assert got == expected


def test_envelope_auto_returns_the_kurtogram_and_errors_name_the_value():
    fs, n = 20000.0, 80000
    rng = np.random.default_rng(3)
    t = (np.arange(n) % 200) / fs
    x = 8 * np.exp(-0.05 * 2 * np.pi * 6000 * t) * np.sin(2 * np.pi * 6000 * t) + rng.standard_normal(n)
    e = hdvib.envelope(x, fs, auto=True)
    lo, hi = e["band"]
    assert lo < 6000 < hi and e["auto"] and e["band_kurtosis"] > 2
    g = e["kurtogram"]
    assert g["best"]["kurtosis"] == e["band_kurtosis"]
    assert [row["bands"] for row in g["levels"][:4]] == [1, 2, 3, 4]
    assert e["peaks"][0]["hz"] == pytest.approx(100.0, abs=0.5)
    with pytest.raises(hdvib.SignalError, match=r"band \[7000, 5000\] Hz is not valid: it must satisfy 0 <= low < high <= 10000 Hz"):
        hdvib.envelope(x, fs, band=(7000, 5000))
    with pytest.raises(hdvib.SignalError, match=r"band \[5000, 12000\] Hz"):
        hdvib.envelope(x, fs, band=(5000, 12000))
    with pytest.raises(hdvib.OptionError, match="auto=True"):
        hdvib.envelope(x, fs)
    with pytest.raises(hdvib.SignalError, match="levels = 20"):
        hdvib.envelope(x, fs, auto=True, levels=20)
    with pytest.raises(hdvib.SignalError, match="empty signal"):
        hdvib.envelope([], fs, band=(1, 2))
    with pytest.raises(hdvib.SignalError, match="not finite"):
        hdvib.envelope([0.0, np.inf, 1.0], fs, band=(1, 2))


def test_indicators_of_noise_and_a_sine_and_the_cli_json(cli, tmp_path):
    n = 100000
    g = np.random.default_rng(7).standard_normal(n)
    i = hdvib.indicators(g)
    assert abs(i["kurtosis"] - 3) < 3 * np.sqrt(24 / n) and abs(i["skewness"]) < 3 * np.sqrt(6 / n)
    assert i["kurtosis"] == pytest.approx(np.mean((g - g.mean()) ** 4) / np.var(g) ** 2, rel=1e-12)
    s = 2.0 * np.cos(2 * np.pi * 25 * np.arange(4000) / 4000)
    i = hdvib.indicators(s)
    assert i["rms"] == pytest.approx(np.sqrt(2), rel=1e-12) and i["peak"] == 2.0
    assert i["crest_factor"] == pytest.approx(np.sqrt(2), rel=1e-12)
    assert i["sideband_ratios"] == []
    fs, x = 20000.0, _am()
    np.save(tmp_path / "am.npy", x)
    expected = json.loads(
        cli("indicators", tmp_path / "am.npy", "--fs", "20000", "--teeth", "200,202", "--rpm", "3000", "--json").stdout
    )
    expected["amplitude_unit"] = None
    assert plain(hdvib.indicators(x, fs, rpm=3000)) == expected
    with pytest.raises(hdvib.OptionError, match="without fs"):
        hdvib.indicators(x, rpm=3000)
    with pytest.raises(hdvib.SignalError, match="constant record"):
        hdvib.indicators(np.ones(10))


def test_orders_of_a_run_up_chirp_and_the_cli_json(cli, tmp_path):
    # sin(4 φ) over a run-up 10 -> 50 rev/s in 10 s, its amplitude growing with the speed
    # squared; with speed_power=2 it is the pure order 4 at amplitude 1.
    fs = 4096.0
    t = np.arange(10 * 4096) / fs
    phi = 2 * np.pi * (10 * t + 2 * t * t)
    x = ((10 + 4 * t) / 50) ** 2 * np.sin(4 * phi)
    o = hdvib.orders(x, fs, angle=phi, max_order=10, speed_power=2)
    assert o["direction"] == "monotone" and o["speed_power"] == 2.0
    assert o["max_rpm"] == pytest.approx(3000, rel=1e-4) and o["min_rpm"] == pytest.approx(600, rel=1e-3)
    assert "referred to the top speed" in o["amplitude_convention"]
    (line,) = [m for m in o["matched"] if m["amplitude"] > 0.1]
    assert (line["family"], line["n"], line["k"]) == ("C0", 4, 0)
    assert line["measured_order"] == pytest.approx(4.0, abs=1e-3) and line["amplitude"] == pytest.approx(1.0, rel=1e-3)
    assert o["order"].shape == o["amplitude"].shape and o["order"][-1] <= 10
    k = int(np.argmax(o["amplitude"]))
    assert abs(o["order"][k] - 4.0) < 0.01
    # As recorded, the envelope stays: the line's amplitude is its mean over the angle grid.
    plain_line = max(hdvib.orders(x, fs, angle=phi, max_order=10)["matched"], key=lambda m: m["amplitude"])
    assert plain_line["amplitude"] < 0.7
    # Equal to the CLI's JSON (report keys; the spectrum arrays are the Python extras).
    np.save(tmp_path / "chirp.npy", np.stack([x, phi], axis=1))
    expected = json.loads(
        cli("orders", tmp_path / "chirp.npy", "--fs", "4096", "--channel", "0", "--angle-channel", "1",
            "--max-order", "10", "--speed-power", "2", "--json").stdout
    )
    got = plain(o)
    for key in ["order", "amplitude"]:
        got.pop(key)
    assert got == expected
    # A tacho of one pulse per revolution gives the same line; a constant rpm is an angle too.
    tacho = (np.sin(phi) > 0).astype(float)
    by_tacho = hdvib.orders(x, fs, tacho=tacho, ppr=1, max_order=10, speed_power=2)
    top = max(by_tacho["matched"], key=lambda m: m["amplitude"])
    assert top["n"] == 4 and abs(top["measured_order"] - 4.0) < 0.01
    steady = hdvib.orders(np.sin(2 * np.pi * 100 * t), fs, rpm=3000, max_order=10)
    assert [(m["family"], m["n"]) for m in steady["matched"]] == [("C0", 2)]


def test_orders_follows_one_direction_and_errors_name_the_argument():
    fs = 4096.0
    t = np.arange(12 * 4096) / fs
    theta = 2 * np.pi * 20 * (1 - np.cos(2 * np.pi * t / 4)) / 2  # 20 revolutions there and back
    x = np.sin(4 * theta)
    with pytest.raises(hdvib.SignalError, match="turns back at sample .*one direction of motion"):
        hdvib.orders(x, fs, angle=theta, max_order=10)
    for direction in ["forward", "reverse"]:
        # (a drive of ratio 11, whose lines 1/11 order apart 60 revolutions resolve)
        o = hdvib.orders(x, fs, angle=theta, teeth=(20, 22), max_order=10, direction=direction)
        assert o["direction"] == direction and o["revolutions"] == pytest.approx(60, abs=0.5)
        top = max(o["matched"], key=lambda m: m["amplitude"])
        assert (top["family"], top["n"]) == ("C0", 4) and top["amplitude"] == pytest.approx(1.0, rel=1e-3)
    with pytest.raises(hdvib.OptionError, match='direction "sideways"'):
        hdvib.orders(x, fs, angle=theta, direction="sideways")
    with pytest.raises(hdvib.OptionError, match="speed_power = 5: must be a number from 0 to 4"):
        hdvib.orders(x, fs, angle=theta, direction="forward", speed_power=5)
    with pytest.raises(hdvib.OptionError, match="min_speed = 1: must be a fraction"):
        hdvib.orders(x, fs, angle=theta, direction="forward", speed_power=2, min_speed=1.0)
    with pytest.raises(hdvib.OptionError, match="one of angle="):
        hdvib.orders(x, fs)
    with pytest.raises(hdvib.OptionError, match="one of angle="):
        hdvib.orders(x, fs, angle=theta, rpm=3000)
    with pytest.raises(hdvib.OptionError, match="ppr = None"):
        hdvib.orders(x, fs, tacho=x)
    with pytest.raises(hdvib.OptionError, match="^ppr = 0: a tacho needs") as e:
        hdvib.orders(x, fs, tacho=x, ppr=0)
    assert "Some" not in str(e.value)
    with pytest.raises(hdvib.OptionError, match="angle = 100 samples: the shaft angle needs one value per sample"):
        hdvib.orders(x, fs, angle=theta[:100])
