"""reproduce against `hdvib reproduce --quick`: the same summary, timings aside."""

import hdvib
from conftest import load_json, plain

# Wall times, which differ from run to run.
TIMINGS = ("wall_time_s", "simulate_s", "balance_s")


def untimed(value):
    """`value` without its timing fields."""
    if isinstance(value, dict):
        return {k: untimed(v) for k, v in value.items() if k not in TIMINGS}
    if isinstance(value, list):
        return [untimed(v) for v in value]
    return value


def test_reproduce_quick_is_the_cli_summary(tmp_path, cli):
    s = hdvib.reproduce(quick=True)
    assert s["mode"] == "quick" and s["hdvib_version"] == hdvib.__version__
    assert [e["preset"] for e in s["experiments"]] == ["exp1", "exp2", "exp3", "exp4"]
    assert all(e["record"]["periods"] == 4 for e in s["experiments"])
    assert "files" not in s and s["wall_time_s"] > 0
    cli("reproduce", "--quick", "--quiet", "--out", tmp_path / "report")
    expected = load_json(tmp_path / "report" / "summary.json")
    del expected["files"]
    assert untimed(plain(s)) == untimed(expected)
