"""Shared fixtures: the `squeal` command the Python results are checked
against, and a comparison of result files without their timings."""

import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]

# Fields that say how long or how much memory a run took, not what it found.
TIMINGS = {"wall_time_s", "stage_times", "peak_memory_mib"}


def without_timings(x):
    """A parsed result file without its timing fields (recursively)."""
    if isinstance(x, dict):
        return {k: without_timings(v) for k, v in x.items() if k not in TIMINGS}
    if isinstance(x, list):
        return [without_timings(v) for v in x]
    return x


@pytest.fixture(scope="session")
def squeal_bin():
    """The command-line program: $SQUEAL_BIN, else the workspace's build."""
    env = os.environ.get("SQUEAL_BIN")
    candidates = [pathlib.Path(env)] if env else [ROOT / "target" / "debug" / "squeal", ROOT / "target" / "release" / "squeal"]
    for c in candidates:
        if c.is_file():
            return str(c)
    pytest.fail(f"no squeal program at {', '.join(map(str, candidates))}: build it (cargo build) or set SQUEAL_BIN")


@pytest.fixture(scope="session")
def cli(squeal_bin):
    """Runs `squeal ARGS…`, fails the test on a non-zero exit, returns stdout."""

    def run(*args, check=True):
        p = subprocess.run([squeal_bin, *map(str, args)], capture_output=True, text=True)
        if check and p.returncode != 0:
            pytest.fail(f"squeal {' '.join(map(str, args))} exited {p.returncode}: {p.stderr}")
        return p

    return run


def read_json(path):
    with open(path) as f:
        return json.load(f)
