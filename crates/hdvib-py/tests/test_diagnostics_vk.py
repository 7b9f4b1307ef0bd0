"""hdvib.vold_kalman: orders of a sweep recovered with their amplitudes, against the truth."""

import numpy as np
import pytest

import hdvib

FS = 600.0


def sweep(seconds=20.0):
    t = np.arange(int(seconds * FS)) / FS
    angle = 2 * np.pi * (10 * t + 15 * t**2 / seconds)
    rpm = 60 * (10 + 30 * t / seconds)
    return t, angle, rpm


def test_orders_of_a_sweep_are_recovered():
    t, angle, rpm = sweep()
    rng = np.random.default_rng(1)
    x = np.cos(angle + 0.3) + 0.5 * np.cos(2 * angle) + 0.05 * rng.standard_normal(t.size)
    out = hdvib.vold_kalman(x, FS, [1.0, 2.0], angle=angle, bandwidth_hz=0.5)
    assert [o["order"] for o in out["orders"]] == [1.0, 2.0]
    middle = slice(int(2 * FS), t.size - int(2 * FS))
    for o, amp in zip(out["orders"], [1.0, 0.5]):
        assert o["amplitude"].shape == t.shape
        np.testing.assert_allclose(o["amplitude"][middle], amp, rtol=0.02)
        np.testing.assert_allclose(o["time_s"], t)
    np.testing.assert_allclose(out["orders"][0]["phase"][middle], 0.3, atol=0.02)
    # The same from the speed at every sample (integrated to the angle by the trapezoid).
    by_speed = hdvib.vold_kalman(x, FS, [1.0, 2.0], rpm=rpm, bandwidth_hz=0.5)
    np.testing.assert_allclose(
        by_speed["orders"][1]["amplitude"][middle], 0.5, rtol=0.02
    )


def test_bad_input_is_refused():
    t, angle, _ = sweep(2.0)
    x = np.cos(angle)
    with pytest.raises(hdvib.OptionError, match="half the sample rate"):
        hdvib.vold_kalman(x, FS, [1.0, 8.0], angle=angle)
    with pytest.raises(hdvib.OptionError, match="orders"):
        hdvib.vold_kalman(x, FS, [], angle=angle)
    with pytest.raises(hdvib.OptionError, match="bandwidth_hz"):
        hdvib.vold_kalman(x, FS, [1.0], angle=angle, bandwidth_hz=0.0)
    with pytest.raises(hdvib.OptionError):
        hdvib.vold_kalman(x, FS, [1.0])
