"""hdvib.sweep: the command line's sweep, here and on a Dask cluster, bit for bit."""

import csv
import json
import os
import signal
import subprocess
import sys
import re
import textwrap
from pathlib import Path

import numpy as np
import pytest

import hdvib
from hdvib import _sweep as sweep_module
from conftest import REPO, start_script

# Six short cases (0.1 s records), two of which fail (a negative stiffness).
SPEC = """
preset = "exp1"
channels = ["yf.acc", "xf.acc", "yf.disp"]
[set]
"simulation.duration" = 0.1
"simulation.settle" = 0.05
[grid]
"operation.input_speed_rpm" = [2000.0, 3000.0]
[zip]
"mesh.stiffness" = [2.5e5, -1.0, 3.5e5]
"""

CASES = ["0000", "0001", "0002", "0003", "0004", "0005"]


@pytest.fixture
def spec(tmp_path):
    path = tmp_path / "spec.toml"
    path.write_text(SPEC)
    return path


def index(out):
    """cases.csv without its wall_s column."""
    with open(os.path.join(out, "cases.csv"), newline="") as f:
        rows = list(csv.reader(f))
    wall = rows[0].index("wall_s")
    return [r[:wall] + r[wall + 1:] for r in rows]


def data(out, case):
    with open(os.path.join(out, "cases", case, "response.npy"), "rb") as f:
        return f.read()


def same_sweep(a, b, cases=CASES):
    assert index(a) == index(b)
    for c in cases:
        if os.path.exists(os.path.join(a, "cases", c, "response.npy")):
            assert data(a, c) == data(b, c), c


# What two runs of one sweep may write differently (docs/sweeps.md): the wall times, the sweep's
# `jobs` and the lock's process id.
TIMES = {"wall_s", "wall_time_s"}


def same_files(a, b):
    """Every file of sweep directory `a` is in `b` and the same byte for byte, but for the
    wall times, run.json's `jobs` and the lock."""
    def files(d):
        return sorted(str(p.relative_to(d)) for p in Path(d).rglob("*") if p.is_file())

    assert files(a) == files(b)
    for name in files(a):
        x, y = (Path(d) / name for d in (a, b))
        if name == ".hdvib-sweep.lock":
            continue
        if name == "cases.csv":
            assert index(a) == index(b)
        elif name.endswith(".json"):
            drop = TIMES | ({"jobs"} if name == "run.json" else set())

            def strip(v):
                v = {k: w for k, w in v.items() if k not in drop}
                # A case's run.json holds a wall time, so its size may differ by a digit.
                v.get("file_sizes", {}).pop("run.json", None)
                return v

            vx, vy = (strip(json.loads(p.read_text())) for p in (x, y))
            assert vx == vy, name
            assert x.read_text().count("\n") == y.read_text().count("\n"), name
        else:
            assert x.read_bytes() == y.read_bytes(), name


def test_a_python_sweep_writes_what_the_cli_writes(cli, spec, tmp_path):
    cli("sweep", spec, "-q", "--out", tmp_path / "cli")
    table = hdvib.sweep(spec, tmp_path / "py", jobs=2)
    same_sweep(tmp_path / "cli", tmp_path / "py")
    same_files(tmp_path / "cli", tmp_path / "py")
    # The index as a table: the columns of cases.csv, numbers as numbers, NaN where it is empty.
    columns = index(tmp_path / "cli")[0]
    assert list(table.columns) == columns[:5] + ["wall_s"] + columns[5:]
    assert list(table["case"]) == CASES
    assert list(table["status"]) == ["ok", "error", "ok", "ok", "error", "ok"]
    assert "mesh.stiffness = -1" in table["error"][1]
    assert np.isnan(table["yf.acc.rms"][1])
    y = hdvib.read(tmp_path / "py" / "cases" / "0002", channel="yf.acc")[0]
    assert table["yf.acc.rms"][2] == pytest.approx(np.sqrt(np.mean(y**2)), rel=1e-12)
    assert list(table["operation.input_speed_rpm"]) == [2000.0] * 3 + [3000.0] * 3
    # A path with TOML's characters in its name is still a path.
    odd = tmp_path / "runs[1]=a.toml"
    odd.write_text(SPEC)
    hdvib.sweep(str(odd), tmp_path / "odd", jobs=2)
    same_sweep(tmp_path / "cli", tmp_path / "odd")
    # The spec as text gives the same sweep; a case directory is a normal run.
    hdvib.sweep(SPEC, tmp_path / "text", jobs=1)
    same_sweep(tmp_path / "cli", tmp_path / "text")
    r = hdvib.read(tmp_path / "text" / "cases" / "0005")
    assert r[1] == 51200.0


def test_without_pandas_the_index_is_a_list_of_dicts(spec, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)
    rows = hdvib.sweep(spec, tmp_path / "out", shard="2/3")
    assert [r["case"] for r in rows] == ["0001", "0004"]
    assert rows[0]["status"] == "error" and rows[0]["mesh.stiffness"] == -1.0


def test_resume_and_shards_give_the_whole_sweep(cli, spec, tmp_path):
    whole = tmp_path / "whole"
    hdvib.sweep(spec, whole)
    # Prepared and one case run (as a worker would), then resumed.
    part = str(tmp_path / "part")
    name, text, base = sweep_module._source(spec)
    assert hdvib._hdvib._sweep_prepare(name, text, base, part) == list(range(6))
    assert hdvib._hdvib._sweep_case(part, 3) == "ok"
    with pytest.raises(hdvib.OutputError, match="pass resume=True"):
        hdvib.sweep(spec, part)
    hdvib.sweep(spec, part, resume=True)
    same_sweep(whole, part)
    # Shards merged by the command line.
    for k in (1, 2):
        hdvib.sweep(spec, tmp_path / f"s{k}", shard=f"{k}/2")
    cli("sweep", "merge", tmp_path / "s1", tmp_path / "s2", "--out", tmp_path / "merged")
    assert index(tmp_path / "merged") == index(whole)


def test_bad_input_raises_the_right_exception(spec, tmp_path):
    with pytest.raises(hdvib.ConfigError, match=r'grid\."mesh\.stifness"'):
        hdvib.sweep('[grid]\n"mesh.stifness" = [1.0]\n', tmp_path / "a")
    with pytest.raises(hdvib.ConfigError, match="cannot read sweep spec missing.toml"):
        hdvib.sweep("missing.toml", tmp_path / "b")
    with pytest.raises(hdvib.OptionError, match='shard "3/2": expected K/N'):
        hdvib.sweep(spec, tmp_path / "c", shard="3/2")
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep")
    with pytest.raises(hdvib.OutputError, match="not a sweep written by hdvib"):
        hdvib.sweep(spec, mine, force=True)
    assert (mine / "notes.txt").read_text() == "keep"
    with pytest.raises(TypeError):
        hdvib.sweep(3, tmp_path / "d")


def test_ctrl_c_stops_a_sweep_and_keeps_its_finished_cases(spec, tmp_path):
    long_spec = tmp_path / "long.toml"
    long_spec.write_text(SPEC.replace('"simulation.duration" = 0.1', '"simulation.duration" = 20.0'))
    script = textwrap.dedent(
        f"""
        import signal
        signal.signal(signal.SIGINT, signal.default_int_handler)
        import hdvib
        print("started", flush=True)
        try:
            hdvib.sweep({str(long_spec)!r}, "out", jobs=1)
        except KeyboardInterrupt:
            print("interrupted", flush=True)
            raise
        """
    )
    p = start_script(script, tmp_path)
    # Once the first case is done.
    done = tmp_path / "out" / "cases" / "0000" / "case.json"
    for _ in range(6000):
        if done.exists() or p.poll() is not None:
            break
        subprocess.run(["sleep", "0.01"])
    p.send_signal(signal.SIGINT)
    try:
        out, err = p.communicate(timeout=60)  # a hang guard, not a timing
    finally:
        if p.poll() is None:
            p.kill()
    assert "interrupted" in out, (out, err)
    assert err.strip().splitlines()[-1] == "KeyboardInterrupt"
    cases = os.listdir(tmp_path / "out" / "cases")
    assert "0000" in cases and all(not c.startswith(".") for c in cases), cases
    assert ",pending," in (tmp_path / "out" / "cases.csv").read_text()


def test_a_dask_cluster_runs_the_cases_bit_identical_to_the_serial_run(tmp_path):
    if os.environ.get("HDVIB_REQUIRE_DASK"):
        import distributed
    else:
        distributed = pytest.importorskip("distributed")
    spec = SPEC.replace('[2.5e5, -1.0, 3.5e5]', '[2.5e5, 3.0e5]')  # four cases
    serial = tmp_path / "serial"
    hdvib.sweep(spec, serial)
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        table = hdvib.sweep(spec, tmp_path / "dask", client=client)
        # Each case ran in a worker process, not here.
        assert len(client.scheduler_info()["workers"]) == 2
    assert list(table["status"]) == ["ok"] * 4
    same_sweep(serial, tmp_path / "dask", cases=CASES[:4])
    same_files(serial, tmp_path / "dask")


def test_a_rerun_names_the_python_arguments_not_the_cli_flags(cli_error, spec, tmp_path):
    out = tmp_path / "out"
    hdvib.sweep(spec, out, shard="1/2")
    # The command line's message names its flags; hdvib.sweep's the same words with its keywords.
    cli_msg = cli_error("sweep", spec, "-q", "--shard", "1/2", "--out", out)
    assert cli_msg == f"--out {out}: holds a sweep already; pass --resume to finish it, or --force to replace it"
    expected = f"out {out}: holds a sweep already; pass resume=True to finish it, or force=True to replace it"
    with pytest.raises(hdvib.OutputError) as e:
        hdvib.sweep(spec, out, shard="1/2")
    assert str(e.value) == expected
    # Through the Dask path's preparation too.
    name, text, base = sweep_module._source(spec)
    with pytest.raises(hdvib.OutputError) as e:
        hdvib._hdvib._sweep_prepare(name, text, base, str(out), "1/2")
    assert str(e.value) == expected
    with pytest.raises(hdvib.OutputError) as e:
        hdvib.sweep(spec, out, shard="2/2", resume=True)
    assert str(e.value) == (
        f'out {out}: holds shard 1/2 of this sweep, not 2/2; resume it with shard="1/2", or give '
        "each shard its own directory"
    )
    with pytest.raises(hdvib.OutputError) as e:
        hdvib.sweep(SPEC.replace("0.1", "0.2"), out, shard="1/2", resume=True)
    assert str(e.value) == (
        f"out {out}: holds a different sweep (another spec, config or case list), so resume=True "
        "cannot continue it; use another out, or force=True to replace it"
    )
    (out / "notes.txt").write_text("keep")
    with pytest.raises(hdvib.OutputError) as e:
        hdvib.sweep(spec, out, shard="1/2", force=True)
    assert str(e.value) == (
        f"out {out}: {out / 'notes.txt'} is not part of the sweep hdvib wrote there, so force=True "
        "will not replace the directory; move it out, or choose another out"
    )
    (out / "notes.txt").unlink()
    # A directory whose own name looks like a flag is shown as it is.
    odd = tmp_path / "a --force b"
    hdvib.sweep(spec, odd, shard="1/2")
    with pytest.raises(hdvib.OutputError) as e:
        hdvib.sweep(spec, odd, shard="1/2")
    assert str(e.value) == expected.replace(str(out), str(odd))
    hdvib.sweep(spec, out, shard="1/2", resume=True)
    hdvib.sweep(spec, out, shard="1/2", force=True)


def docs_dask_example():
    """The Python block of docs/python.md's "Sweeps from Python"."""
    text = (REPO / "docs" / "python.md").read_text()
    section = text.split("## Sweeps from Python", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```python\n(.*?)```", section, re.S)
    assert len(blocks) == 1, blocks
    return blocks[0]


def test_the_docs_dask_example_runs_as_a_script(tmp_path):
    if os.environ.get("HDVIB_REQUIRE_DASK"):
        import distributed  # noqa: F401
    else:
        pytest.importorskip("distributed")
    script = tmp_path / "speeds.py"
    script.write_text(docs_dask_example())
    run = lambda: subprocess.run(  # noqa: E731
        [sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True, timeout=1200
    )
    p = run()
    assert p.returncode == 0, p.stderr
    # The table it prints: six cases, their speeds, and both sweeps' files the same.
    rows = [line.split() for line in p.stdout.strip().splitlines()[1:]]
    assert [float(r[1]) for r in rows] == [1000.0] * 2 + [2000.0] * 2 + [3000.0] * 2, p.stdout
    assert all(float(r[2]) > 0 and float(r[3]) > 0 for r in rows), p.stdout
    same_sweep(tmp_path / "out" / "speeds", tmp_path / "out" / "speeds-dask")
    # Run again, it is refused in Python's terms.
    p = run()
    assert p.returncode == 1
    assert p.stderr.strip().splitlines()[-1] == (
        f"hdvib.errors.OutputError: out {tmp_path / 'out' / 'speeds'}: holds a sweep already; "
        "pass resume=True to finish it, or force=True to replace it"
    ), p.stderr
