"""Shared fixtures: the hdvib command line (the oracle), and a helper that runs it."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def hdvib_bin():
    """The CLI binary: $HDVIB_BIN, default <repo>/target/release/hdvib."""
    path = Path(os.environ.get("HDVIB_BIN", REPO / "target" / "release" / "hdvib")).resolve()
    if not path.is_file():
        pytest.skip(
            f"the hdvib CLI is not at {path} (build it with `cargo build --release -p hdvib-cli`, "
            "or set HDVIB_BIN): the comparisons with the command line need it"
        )
    return path


@pytest.fixture(scope="session")
def cli(hdvib_bin):
    """Runs `hdvib ARGS...` in `cwd`; returns the completed process (check=False)."""

    def run(*args, cwd=None, check=True):
        p = subprocess.run(
            [str(hdvib_bin), *map(str, args)],
            cwd=cwd,
            capture_output=True,
            text=True,
            timeout=300,
        )
        if check and p.returncode != 0:
            raise AssertionError(f"hdvib {' '.join(map(str, args))} failed: {p.stderr}")
        return p

    return run


@pytest.fixture(scope="session")
def cli_error(cli):
    """The one-line message of a failing CLI command, without its `error: ` prefix."""

    def error(*args, cwd=None):
        p = cli(*args, cwd=cwd, check=False)
        assert p.returncode == 1, p.stderr
        line = p.stderr.strip()
        assert line.startswith("error: ") and "\n" not in line, line
        return line[len("error: "):]

    return error


def plain(value):
    """A report with its numpy arrays as lists, comparable with the JSON the CLI writes."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, list):
        return [plain(v) for v in value]
    return value


def load_json(path):
    with open(path) as f:
        return json.load(f)


def start_script(script, cwd):
    """Starts `python -c script` in `cwd` (pipes for its output) and returns once it has printed
    its first line, which must be `started`."""
    p = subprocess.Popen(
        [sys.executable, "-c", script],
        cwd=cwd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert p.stdout.readline().strip() == "started"
    return p
