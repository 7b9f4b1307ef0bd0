"""hdvib.fit: a twin of known stiffness recovered, the spec as a dict or a file, its errors."""

import math
import signal
import textwrap
import time

import numpy as np
import pytest

import hdvib
from conftest import start_script

# The twin's truth: exp1 with this mesh stiffness (N/m), recorded by the housing accelerometer.
STIFFNESS = 302362.5
SPEEDS = (3000.0, 2400.0)


def twin_config(rpm):
    return (
        hdvib.Config.preset("exp1")
        .set("mesh.stiffness", STIFFNESS)
        .set("sensor.noise_density", 1e-9)
        .set("simulation.settle", 0.3)
        .set("simulation.periods", 2)
        .set("operation.input_speed_rpm", rpm)
    )


@pytest.fixture(scope="module")
def records():
    """The twin's two records, (samples in m/s^2, sample rate in Hz)."""
    out = []
    for rpm in SPEEDS:
        r = hdvib.simulate(twin_config(rpm), channels=["sensor.acc"])
        out.append((np.array(r["sensor.acc"]), r.sample_rate))
    return out


def spec_dict(**extra):
    """The twin's fit: mesh.stiffness in [1e5, 1e6] from the default start, one start."""
    spec = {
        "starts": 1,
        "records": [{"channel": "sensor.acc", "rpm": rpm} for rpm in SPEEDS],
        "params": {"mesh.stiffness": {"min": 1e5, "max": 1e6}},
    }
    spec.update(extra)
    return spec


@pytest.fixture(scope="module")
def fitted(records):
    return hdvib.fit(spec_dict(), records=records)


def test_the_twin_s_stiffness_is_recovered(fitted):
    (p,) = fitted.params
    assert p["key"] == "mesh.stiffness"
    value, se = p["value"], p["std_error"]
    # The start is the base model's (exp1's) stiffness, not the truth.
    assert p["start"] == hdvib.Config.preset("exp1").get("mesh.stiffness") != STIFFNESS
    assert abs(value - STIFFNESS) <= 0.01 * STIFFNESS
    assert se > 0 and abs(value - STIFFNESS) <= 3 * se
    assert p["verdict"] == "identified"
    assert p["interval_95"][0] < value < p["interval_95"][1]
    assert fitted.values == {"mesh.stiffness": value}
    assert fitted.correlation.shape == (1, 1) and fitted.correlation[0, 0] == 1.0
    assert fitted.singular_values.shape == (1,) and fitted.singular_values[0] > 0
    assert [r["rpm"] for r in fitted.records] == list(SPEEDS)
    assert [r["path"] for r in fitted.records] == ["<array>", "<array>"]
    assert len(fitted.starts) == 1 and fitted.starts[0]["completed"]
    assert len(fitted.history) == fitted.evaluations > 0
    assert fitted.cost == fitted.starts[fitted.best_start]["cost"]
    assert not fitted.interrupted
    assert fitted.notes == []


def test_the_result_holds_the_fitted_config_and_the_report(fitted):
    value = fitted.params[0]["value"]
    cfg = fitted.config
    assert isinstance(cfg, hdvib.Config)
    assert cfg.get("mesh.stiffness") == value
    # Everything else is the base model's.
    base = hdvib.Config.preset("exp1").set("mesh.stiffness", value)
    assert cfg == base
    # The fitted TOML reads back, and a change starts from the fitted model.
    assert hdvib.Config.from_toml(fitted.fitted_toml()) == base
    assert cfg.copy().set("simulation.periods", 1).get("mesh.stiffness") == value
    d = fitted.to_dict()
    assert list(d) == [
        "params", "correlation", "singular_values", "singular_vectors", "cost",
        "residual_variance", "degrees_of_freedom", "residuals", "records", "best_start",
        "starts", "history", "evaluations", "forward_evaluations", "forward_evaluation_s",
        "interrupted",
    ]
    assert d["params"][0]["value"] == value and d["cost"] == fitted.cost
    d["params"].clear()
    assert fitted.to_dict()["params"], "to_dict() is a copy"


def test_a_dict_and_a_file_with_npy_records_fit_alike(records, fitted, tmp_path, monkeypatch):
    for i, (x, _) in enumerate(records):
        np.save(tmp_path / f"r{i}.npy", x)
    fs = records[0][1]
    entries = "".join(
        f'[[records]]\npath = "r{i}.npy"\nchannel = "sensor.acc"\nrpm = {rpm}\nfs = {fs}\n'
        for i, rpm in enumerate(SPEEDS)
    )
    spec = tmp_path / "spec" / "fit.toml"
    spec.parent.mkdir()
    # Paths are relative to the spec's directory.
    spec.write_text(
        'starts = 1\n' + entries.replace('path = "r', 'path = "../r')
        + '[params]\n"mesh.stiffness" = { min = 1e5, max = 1e6 }\n'
    )
    from_file = hdvib.fit(spec)
    # A dict's paths are relative to the current directory; records= paths replace them.
    monkeypatch.chdir(tmp_path)
    with_paths = spec_dict()
    for i, r in enumerate(with_paths["records"]):
        r["path"], r["fs"] = f"r{i}.npy", fs
    from_dict_paths = hdvib.fit(with_paths)
    replaced = hdvib.fit(str(spec), records=["r0.npy", tmp_path / "r1.npy"], quiet=False)
    for f in (from_file, from_dict_paths, replaced):
        assert f.values == fitted.values
        assert f.params == [dict(p, interval_95=f.params[0]["interval_95"]) for p in fitted.params]
        assert np.array_equal(f.params[0]["interval_95"], fitted.params[0]["interval_95"])
        assert f.cost == fitted.cost and f.config == fitted.config
    assert [r["path"] for r in from_file.records] == ["../r0.npy", "../r1.npy"]
    assert [r["path"] for r in replaced.records] == [
        str(tmp_path / "r0.npy"), str(tmp_path / "r1.npy")
    ]


def error(kind, spec, records=None):
    with pytest.raises(kind) as e:
        hdvib.fit(spec, records=records)
    message = str(e.value)
    assert "\n" not in message, message
    assert isinstance(e.value, hdvib.HdvibError) and isinstance(e.value, ValueError)
    return message


def test_bad_specs_and_records_raise_naming_the_field(records, tmp_path):
    m = error(hdvib.ConfigError, spec_dict(bogus=1), records)
    assert m.startswith("<dict>: bogus: unknown key; expected one of base, set, records"), m
    bad = spec_dict(params={"mesh.stiffness": {"min": 1e6, "max": 1e5}})
    m = error(hdvib.ConfigError, bad, records)
    assert m == '<dict>: params."mesh.stiffness".min: min = 1000000 must be below max = 100000', m
    x, fs = records[0]
    x = x.copy()
    x[10] = math.nan
    m = error(hdvib.SignalError, spec_dict(), [(x, fs), records[1]])
    assert m == "<dict>: records[0] (<array>): sample 10 is NaN: a record must be finite", m
    m = error(hdvib.SignalError, spec_dict(), [(x.reshape(2, -1), fs), records[1]])
    assert m.startswith("<dict>: records[0]: an array of shape [2, 103424]; a record is a 1-D"), m
    m = error(hdvib.ConfigError, spec_dict(), records[:1])
    assert m == "<dict>: records: 1 given for the spec's 2 [[records]] entries", m
    m = error(hdvib.ConfigError, spec_dict(), [x for x, _ in records])
    assert m.startswith("<dict>: records[0].fs: missing: records[0] is given as an array"), m
    given_fs = spec_dict()
    given_fs["records"][0]["fs"] = 1000.0
    m = error(hdvib.ConfigError, given_fs, records)
    assert m.startswith("<dict>: records[0].fs: 1000 Hz, but records[0] is given with"), m
    scaled = spec_dict()
    scaled["records"][1]["unit"] = "g"
    m = error(hdvib.ConfigError, scaled, records)
    assert m.startswith("<dict>: records[1].unit: applies to a record read from a file"), m
    m = error(hdvib.ConfigError, spec_dict(params={"mesh.stifness": {"min": 1e5, "max": 1e6}}), records)
    assert m.startswith('<dict>: params."mesh.stifness": mesh.stifness is not a key'), m
    # A record file that cannot be read; a spec file that does not exist.
    m = error(hdvib.SignalError, spec_dict(), [records[0], tmp_path / "none.npy"])
    assert m.startswith(f"<dict>: records[1] ({tmp_path / 'none.npy'}): "), m
    m = error(hdvib.ConfigError, tmp_path / "none.toml")
    assert m.startswith(f"cannot read fit spec {tmp_path / 'none.toml'}: "), m
    with pytest.raises(TypeError, match="spec_or_dict"):
        hdvib.fit(42)
    with pytest.raises(TypeError, match=r"spec value for records\[0\]\.rpm"):
        hdvib.fit(spec_dict(records=[{"channel": "sensor.acc", "rpm": object()}]))


def test_ctrl_c_raises_keyboard_interrupt(tmp_path):
    script = textwrap.dedent(
        f"""
        import signal, time
        signal.signal(signal.SIGINT, signal.default_int_handler)
        import numpy as np
        import hdvib
        cfg = (hdvib.Config.preset("exp1").set("mesh.stiffness", {STIFFNESS})
               .set("simulation.settle", 0.3).set("simulation.periods", 2))
        r = hdvib.simulate(cfg, channels=["sensor.acc"])
        spec = {{"starts": 256, "max_evaluations": 100000,
                 "records": [{{"channel": "sensor.acc", "rpm": 3000.0}}],
                 "params": {{"mesh.stiffness": {{"min": 1e5, "max": 1e6}}}}}}
        print("started", flush=True)
        try:
            hdvib.fit(spec, records=[(np.array(r["sensor.acc"]), r.sample_rate)])
        except KeyboardInterrupt:
            print("interrupted", flush=True)
            raise
        print("finished", flush=True)
        """
    )
    p = start_script(script, tmp_path)
    time.sleep(1.0)
    p.send_signal(signal.SIGINT)
    try:
        out, err = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
    # The 60 s timeout is a hang guard, not a timing: the 256 starts run for minutes.
    assert "interrupted" in out, (out, err)
    assert err.strip().splitlines()[-1] == "KeyboardInterrupt"
    assert p.returncode != 0
