"""hdvib.simulate and hdvib.Run against `hdvib simulate` (bit for bit), zero copy, save, interrupts."""

import os
import signal
import textwrap
import time

import numpy as np
import pytest

import hdvib
from conftest import load_json, start_script

SHORT = ("simulation.periods", 1)


def short():
    return hdvib.Config.preset("exp1").set(*SHORT)


@pytest.fixture(scope="module")
def run_all():
    return hdvib.simulate(short())


def test_data_equals_the_cli_bit_for_bit(run_all, cli, tmp_path):
    cli("simulate", "--set", "simulation.periods=1", "--out", tmp_path / "cli")
    ref = np.load(tmp_path / "cli" / "response.npy")
    assert run_all.data.dtype == np.float64
    assert run_all.data.shape == ref.shape == (103424, 27)
    assert np.array_equal(run_all.data, ref)
    manifest = load_json(tmp_path / "cli" / "run.json")
    assert run_all.channels == [c["name"] for c in manifest["channels"]]
    assert run_all.units == [c["unit"] for c in manifest["channels"]]


def test_save_writes_what_the_cli_writes(cli, tmp_path):
    cfg = short()
    for name, args, kwargs, channels in [
        ("npy", [], {}, None),
        (
            "csv",
            ["--channels", "yf.acc,xf.disp", "--format", "csv", "--wav", "yf.acc"],
            {"format": "csv", "wav": "yf.acc"},
            ["yf.acc", "xf.disp"],
        ),
        ("f32", ["--channels", "yf.acc", "--dtype", "f32"], {"dtype": "f32"}, ["yf.acc"]),
    ]:
        r = hdvib.simulate(cfg, channels=channels)
        r.save(tmp_path / f"py-{name}", **kwargs)
        cli("simulate", "--set", "simulation.periods=1", *args, "--out", tmp_path / f"cli-{name}")
        py_dir, cli_dir = tmp_path / f"py-{name}", tmp_path / f"cli-{name}"
        assert sorted(os.listdir(py_dir)) == sorted(os.listdir(cli_dir))
        for f in os.listdir(cli_dir):
            if f != "run.json":
                assert (py_dir / f).read_bytes() == (cli_dir / f).read_bytes(), f
        py_json, cli_json = load_json(py_dir / "run.json"), load_json(cli_dir / "run.json")
        assert py_json.pop("wall_time_s") >= 0 and cli_json.pop("wall_time_s") >= 0
        assert py_json == cli_json
    # float32 is the float64 record rounded.
    narrow = np.load(tmp_path / "py-f32" / "response.npy")
    assert narrow.dtype == np.float32
    assert np.array_equal(narrow[:, 0], hdvib.simulate(cfg, channels=["yf.acc"]).data[:, 0].astype(np.float32))
    with pytest.raises(hdvib.OptionError, match='dtype "f16"'):
        hdvib.simulate(cfg, channels=["yf.acc"]).save(tmp_path / "bad", dtype="f16")
    # The manifest property is run.json of the default save.
    m = hdvib.simulate(cfg).manifest
    saved = load_json(tmp_path / "py-npy" / "run.json")
    assert m["samples"] == saved["samples"] and m["config"]["mesh"]["series"].tolist() == saved["config"]["mesh"]["series"]


def test_the_record_is_not_copied(run_all):
    d = run_all.data
    assert d.flags.f_contiguous and not d.flags.c_contiguous and not d.flags.owndata
    assert not d.flags.writeable
    # The chain of bases ends in the Rust-owned buffer, not in an array that owns a copy.
    base = d
    while isinstance(base, np.ndarray):
        assert not base.flags.owndata
        base = base.base
    assert type(base).__name__ == "PySliceContainer"
    assert d.T.flags.c_contiguous
    col = run_all["yf.acc"]
    j = run_all.channels.index("yf.acc")
    assert np.shares_memory(col, d) and not col.flags.owndata and col.flags.c_contiguous
    assert np.array_equal(col, d[:, j])
    assert np.shares_memory(run_all.data, d)


def test_run_attributes(run_all):
    r = run_all
    assert len(r) == r.samples == 103424
    assert r.sample_rate == 51200.0 and r.t0 == 0.5 and r.synchronous
    assert r.duration == pytest.approx(2.02)
    t = r.time
    assert t[0] == r.t0 and t.shape == (len(r),)
    assert np.allclose(np.diff(t), 1 / r.sample_rate)
    assert "yf.acc" in r and "zz.acc" not in r
    assert r.units[r.channels.index("tf.acc")] == "rad/s^2"
    assert "samples=103424" in repr(r)
    with pytest.raises(KeyError, match="its channels are xw.disp, xw.vel"):
        r["zz"]


def test_bad_channels_and_outputs(cli_error, tmp_path):
    cfg = short()
    with pytest.raises(hdvib.ConfigError) as e:
        hdvib.simulate(cfg, channels="yf.acc,zz")
    cli_msg = cli_error("simulate", "--set", "simulation.periods=1", "--channels", "yf.acc,zz", "--out", tmp_path / "x")
    assert str(e.value) == cli_msg.replace("--channels: ", "channels: ")
    r = hdvib.simulate(cfg, channels=["yf.acc"])
    with pytest.raises(hdvib.OutputError, match="not among the recorded --channels"):
        r.save(tmp_path / "w", wav="xf.acc")
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("keep")
    with pytest.raises(hdvib.OutputError) as e:
        r.save(tmp_path / "mine")
    # The command line's message, in the terms of save(): its dir and force=True.
    cli_msg = cli_error("simulate", "--set", "simulation.periods=1", "--out", tmp_path / "mine")
    assert "--out" in cli_msg and "--force" in cli_msg
    assert str(e.value) == cli_msg.replace("--out ", "dir ", 1).replace("--force", "force=True")
    with pytest.raises(hdvib.OutputError, match="not an hdvib output"):
        r.save(tmp_path / "mine", force=True)
    assert (tmp_path / "mine" / "notes.txt").read_text() == "keep"
    r.save(tmp_path / "out")
    with pytest.raises(hdvib.OutputError, match="pass force=True to replace it"):
        r.save(tmp_path / "out")
    r.save(tmp_path / "out", force=True)
    with pytest.raises(hdvib.OptionError):
        r.save(tmp_path / "bad", format="mat")
    assert sorted(os.listdir(tmp_path)) == ["mine", "out"]


def test_limits_and_simulation_errors(cli_error, tmp_path):
    cfg = short()
    with pytest.raises(hdvib.SimulationError) as e:
        hdvib.simulate(cfg, max_steps=1e3)
    assert str(e.value) == cli_error(
        "simulate", "--set", "simulation.periods=1", "--max-steps", "1000", "--out", tmp_path / "x"
    )
    bad = hdvib.Config.preset("exp1").set(*SHORT).set("simulation.sample_rate", 1000)
    with pytest.raises(hdvib.ConfigError) as e:
        hdvib.simulate(bad)
    assert str(e.value) == cli_error(
        "simulate", "--set", "simulation.periods=1", "--set", "simulation.sample_rate=1000",
        "--out", tmp_path / "x",
    )


def test_progress_bar_runs():
    r = hdvib.simulate(short(), channels="yf.acc", progress=True)
    assert r.channels == ["yf.acc"]


def test_ctrl_c_raises_keyboard_interrupt_promptly(tmp_path):
    script = textwrap.dedent(
        """
        import signal, sys, time
        signal.signal(signal.SIGINT, signal.default_int_handler)
        import hdvib
        cfg = hdvib.Config.preset("exp1").set("simulation.periods", 200)
        print("started", flush=True)
        t = time.monotonic()
        try:
            hdvib.simulate(cfg, channels=["yf.acc"])
        except KeyboardInterrupt:
            print(f"interrupted after {time.monotonic() - t:.3f} s", flush=True)
            raise
        print("finished", flush=True)
        """
    )
    p = start_script(script, tmp_path)
    time.sleep(1.0)
    p.send_signal(signal.SIGINT)
    try:
        out, err = p.communicate(timeout=20)
    finally:
        if p.poll() is None:
            p.kill()
    # The 20 s timeout is a hang guard, not a timing.
    assert "interrupted after" in out, (out, err)
    assert err.strip().splitlines()[-1] == "KeyboardInterrupt"
    assert p.returncode != 0
    assert os.listdir(tmp_path) == []


def test_repeat_period_equals_the_cli_and_tiles_the_integrated_period(cli, tmp_path):
    cfg = hdvib.Config.preset("exp1").set("simulation.periods", 2).set("simulation.repeat_period", True)
    run = hdvib.simulate(cfg, channels="yf.acc,tc.vel")
    cli("simulate", "--set", "simulation.periods=2", "--set", "simulation.repeat_period=true",
        "--channels", "yf.acc,tc.vel", "--out", tmp_path / "cli")
    assert np.array_equal(run.data, np.load(tmp_path / "cli" / "response.npy"))
    unit = load_json(tmp_path / "cli" / "run.json")["stats"]["repeated"]
    assert unit["unit_samples"] == 103424 and unit["periodicity_defect"] <= 1e-9
    m = unit["unit_samples"]
    assert np.array_equal(run.data[m:], run.data[:m])
    # The first period is the integration's own.
    full = hdvib.simulate(hdvib.Config.preset("exp1").set(*SHORT), channels="yf.acc,tc.vel")
    assert np.array_equal(run.data[:m], full.data)


def test_sensor_acc_is_a_channel_that_leaves_the_others_alone():
    cfg = hdvib.Config.preset("exp1").set("simulation.duration", 0.02).set("simulation.settle", 0.1)
    with_sensor = hdvib.simulate(cfg, channels=["yf.acc", "sensor.acc"])
    without = hdvib.simulate(cfg, channels="yf.acc")
    assert with_sensor.channels == ["yf.acc", "sensor.acc"]
    assert with_sensor.units == ["m/s^2", "m/s^2"]
    assert np.array_equal(with_sensor.data[:, 0], without.data[:, 0])
    # The ADC's output: a whole number of steps (docs/model.md §14.5), code * step in floating
    # point, so the division back is whole to rounding.
    step = with_sensor.manifest["stats"]["sensor"]["acceleration_per_count"]
    codes = with_sensor.data[:, 1] / step
    assert np.abs(codes - np.round(codes)).max() < 1e-9
    assert np.abs(codes).max() > 0
