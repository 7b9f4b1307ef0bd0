"""hdvib.speed: the input speed of a record without a tachometer (docs/model.md §17.3)."""

import json

import numpy as np
import pytest

import hdvib

FS = 8192.0


def run_up(seconds=4.0, strong_harmonic=True, seed=1):
    """Order 2 (amplitude 1) of a 1500 -> 3000 rpm run-up over 4 s, order 4 three times as
    strong, Gaussian noise of 0.1 (at 0.3 the default segment of 1024 samples, B = 8 Hz, reads
    up to 0.58 % off: the noise in the band, docs/model.md §17.3); with the true speed."""
    t = np.arange(int(seconds * FS)) / FS
    rpm = 1500.0 + 375.0 * t
    revs = (1500.0 * t + 0.5 * 375.0 * t**2) / 60.0
    x = np.cos(2 * np.pi * 2 * revs)
    if strong_harmonic:
        x += 3.0 * np.cos(2 * np.pi * 4 * revs)
    x += 0.1 * np.random.default_rng(seed).standard_normal(t.size)
    return x, lambda s: 1500.0 + 375.0 * s


def test_speed_tracks_a_run_up_within_half_a_percent_and_guards_the_harmonic():
    x, truth = run_up()
    s = hdvib.speed(x, FS)
    assert list(s)[:2] == ["time_s", "rpm"]
    t, rpm = s["time_s"], s["rpm"]
    assert isinstance(rpm, np.ndarray) and t.shape == rpm.shape
    assert s["guard_moved"] == 0.5  # the stronger order 4 was taken back to order 2
    margin = s["segment"] / FS + 2.0 / s["bandwidth_hz"]
    inside = (t >= margin) & (t <= 4.0 - margin)
    assert inside.sum() > 20
    error = np.abs(rpm[inside] / truth(t[inside]) - 1.0)
    assert error.max() < 0.005, error.max()
    # Without the guard the stronger harmonic is followed as order 2: twice the speed.
    u = hdvib.speed(x, FS, guard=0.0)
    assert u["guard_moved"] is None
    assert np.allclose(u["rpm"][inside] / truth(t[inside]), 2.0, rtol=0.005)


def test_speed_matches_the_command_line(cli, tmp_path):
    x, _ = run_up()
    path = tmp_path / "x.npy"
    np.save(path, x)
    p = cli("speed", path, "--fs", FS, "--json", cwd=tmp_path)

    expected = json.loads(p.stdout)
    s = hdvib.speed(x, FS)
    np.testing.assert_allclose(s["rpm"], expected["rpm"], rtol=1e-12)
    np.testing.assert_allclose(s["time_s"], expected["time_s"], rtol=1e-12)


def test_speed_errors():
    x, _ = run_up(seconds=0.2)
    with pytest.raises(hdvib.SignalError, match="too short"):
        hdvib.speed(x, FS)
    x, _ = run_up(seconds=2.0)
    with pytest.raises(hdvib.SignalError, match="Nyquist"):
        hdvib.speed(x, FS, near_hz=5000.0)
    with pytest.raises(hdvib.SignalError, match="no ridge found"):
        hdvib.speed(np.random.default_rng(2).standard_normal(16384), FS)
    with pytest.raises(hdvib.OptionError, match="order = -1"):
        hdvib.speed(x, FS, order=-1.0)
