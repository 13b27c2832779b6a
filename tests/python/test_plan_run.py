"""posh.plan and posh.run equal `posh plan --json` and `posh run --json` (apart from timing
fields), are deterministic, and release the GIL while planning."""

import threading
import time

import numpy as np
import pytest

import posh
from conftest import cli_json, scene_path, without_timing


@pytest.mark.parametrize("planner,params", [("POSH", {"chains": 3}), ("GPMP2", {})])
def test_plan_equals_the_cli(tmp_path, planner, params):
    path = scene_path("narrow_passage.yaml")
    sets = [a for k, v in params.items() for a in ("--set", "%s=%s" % (k, v))]
    expected = cli_json(tmp_path, "plan", path, "--planner", planner, "--time-limit", 1.0, *sets)
    result = posh.plan(posh.load_scene(path), planner=planner, params=params, time_limit=1.0)
    assert without_timing(result.json) == without_timing(expected)
    assert result.status == expected["status"] and result.cost == expected["cost"]
    assert result.path.shape == (len(expected["path"]), 2)
    np.testing.assert_array_equal(result.path, np.array(expected["path"]))
    assert result.time_ms > 0


@pytest.mark.parametrize("planner", ["POSH", "ORCA"])
def test_run_equals_the_cli(tmp_path, multi_obstacle, planner):
    expected = cli_json(tmp_path, "run", scene_path("multi_obstacle.yaml"), "--planner", planner,
                        "--seed", 3, "--budget", 0.5)
    result = posh.run(multi_obstacle, planner=planner, seed=3, budget=0.5)
    assert without_timing(result.json) == without_timing(expected)
    assert set(result.metrics) == set(expected) - {"trajectory", "steps_detail"}
    assert result.success == expected["success"] and result.collided == expected["collided"]
    assert result.trajectory.shape == (len(expected["trajectory"]), 5)
    assert len(result.steps) == expected["steps"]


def test_run_is_deterministic():
    scene = posh.generate("crossing", 2)
    a = posh.run(scene, planner="GPMP2", seed=5, budget=0.5)
    b = posh.run(scene, planner="GPMP2", seed=5, budget=0.5)
    assert without_timing(a.json) == without_timing(b.json)
    c = posh.run(scene, planner="GPMP2", seed=6, budget=0.5)
    assert not np.array_equal(a.trajectory[:, 1:4], c.trajectory[:, 1:4])  # another world


def test_plan_releases_the_gil(multi_obstacle):
    # RRTstar plans for its whole time limit (0.6 s). With the GIL held, this thread would stop
    # for all of it; released, it keeps running, with gaps of a thread switch at most.
    started, done = threading.Event(), threading.Event()

    def plan():
        started.set()
        posh.plan(multi_obstacle, planner="RRTstar", time_limit=0.6)
        done.set()

    worker = threading.Thread(target=plan)
    worker.start()
    started.wait()
    stamps = [time.perf_counter()]
    while not done.is_set():
        stamps.append(time.perf_counter())
    worker.join()
    gaps = np.diff(stamps)
    assert stamps[-1] - stamps[0] > 0.4
    assert gaps.max() < 0.25, "this thread stopped for %.3f s" % gaps.max()


def test_parameters_are_the_planners_own(multi_obstacle):
    defaults = posh.parameters("POSH")
    assert defaults["chains"] == "6" and "safety_distance" in defaults
    assert set(posh.planners()) >= {"POSH", "GPMP2", "GPMPGraph", "RRTstar"}
    # Every listed parameter is accepted back with its default value, which changes nothing.
    explicit = posh.plan(multi_obstacle, params=defaults, time_limit=1.0)
    implicit = posh.plan(multi_obstacle, time_limit=1.0)
    assert without_timing(explicit.json) == without_timing(implicit.json)
    with pytest.raises(posh.ParameterError, match="unknown planner"):
        posh.parameters("Nope")
