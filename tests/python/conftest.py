"""Shared by the pytest suite of the posh module (run through CTest as python.pytest, with
PYTHONPATH=build/python, POSH_CLI = the posh tool and POSH_SOURCE_DIR = the repository)."""

import json
import os
import subprocess

import pytest

SOURCE_DIR = os.environ.get("POSH_SOURCE_DIR",
                            os.path.dirname(os.path.dirname(os.path.dirname(__file__))))
CLI = os.environ.get("POSH_CLI", os.path.join(SOURCE_DIR, "build", "posh"))

# Fields that measure time: they differ between any two runs, Python or CLI.
TIMING_FIELDS = {"time_ms", "time_first_ms", "time_step_ms", "time_step_p95_ms", "compute_ms",
                 "limit_ms", "episode_ms", "wall_ms"}


def scene_path(name):
    return os.path.join(SOURCE_DIR, "scenes", name)


def cli(*args, check=True):
    """Runs the posh tool; returns (exit code, stdout, stderr)."""
    p = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, cwd=SOURCE_DIR)
    if check and p.returncode != 0:
        raise AssertionError("posh %s failed (%d): %s" % (" ".join(map(str, args)), p.returncode,
                                                          p.stderr))
    return p.returncode, p.stdout, p.stderr


def cli_json(tmp_path, *args):
    out = tmp_path / "cli.json"
    cli(*args, "--json", out)
    with open(out) as f:
        return json.load(f)


def without_timing(value):
    """value with every timing field removed, recursively."""
    if isinstance(value, dict):
        return {k: without_timing(v) for k, v in value.items() if k not in TIMING_FIELDS}
    if isinstance(value, list):
        return [without_timing(v) for v in value]
    return value


@pytest.fixture
def multi_obstacle():
    import posh
    return posh.load_scene(scene_path("multi_obstacle.yaml"))
