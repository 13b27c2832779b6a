"""Every documented error is an exception of posh carrying the CLI's message."""

import json

import pytest

import posh
from conftest import cli, scene_path


def cli_error(*args):
    code, _, err = cli(*args, check=False)
    assert code == 2, err
    return err


def test_bad_scene_file_is_a_scene_error_with_the_cli_message(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\nworkspace: {dimension: 2, lower: [0, 0], upper: [10, 10]}\n"
                   "robot: {radius: -1, max_speed: 1}\nstart: [1, 1]\ngoal: [9, 9]\n"
                   "horizon: {duration: 10, dt: 0.5}\nobstacles: []\n")
    with pytest.raises(posh.SceneError) as e:
        posh.load_scene(str(bad))
    assert e.value.file == str(bad) and e.value.line == 3 and e.value.field.startswith("robot")
    assert "error " + str(e.value) + "\n" == cli_error("plan", bad)
    assert isinstance(e.value, ValueError) and isinstance(e.value, posh.PoshError)


def test_missing_scene_file_and_bad_yaml_text():
    with pytest.raises(posh.SceneError) as e:
        posh.load_scene("/nonexistent/scene.yaml")
    assert e.value.line == 0 and "/nonexistent/scene.yaml" in str(e.value)
    with pytest.raises(posh.SceneError, match="<string>"):
        posh.scene_from_yaml("name: [unclosed")


def test_unknown_planner_and_bad_parameters_are_parameter_errors(multi_obstacle):
    path = scene_path("multi_obstacle.yaml")
    with pytest.raises(posh.ParameterError) as e:
        posh.plan(multi_obstacle, planner="NoSuchPlanner")
    assert "posh plan: " + str(e.value) + "\n" == cli_error("plan", path, "--planner",
                                                           "NoSuchPlanner")
    with pytest.raises(posh.ParameterError) as e:
        posh.run(multi_obstacle, params={"chains": 0})
    assert "posh run: " + str(e.value) + "\n" == cli_error("run", path, "--set", "chains=0")
    with pytest.raises(posh.ParameterError, match="no_such_parameter"):
        posh.plan(multi_obstacle, params={"no_such_parameter": 1})


def test_times_and_seeds_out_of_range(multi_obstacle):
    with pytest.raises(posh.ParameterError) as e:
        posh.plan(multi_obstacle, time_limit=0)
    assert "time_limit must be in (0, 86400] s" in str(e.value)
    with pytest.raises(posh.ParameterError, match="budget must be in"):
        posh.run(multi_obstacle, budget=1e9)
    with pytest.raises(posh.ParameterError, match="seed"):
        posh.run(multi_obstacle, seed=-1)
    with pytest.raises(posh.ParameterError, match="unknown"):
        posh.generate("no_such_family", 1)


def test_bad_track_import(tmp_path):
    with pytest.raises(posh.SceneError, match="fps must be > 0"):
        posh.import_tracks(scene_path("tracks/building_people.txt"), fps=0, radius=0.3,
                           start=(15, 3), goal=(15, 17))
    bad = tmp_path / "t.txt"
    bad.write_text("0 1 2.0 3.0\nzero 1 2 3\n")
    with pytest.raises(posh.SceneError) as e:
        posh.import_tracks(bad, fps=10, radius=0.3, start=(0, 0), goal=(1, 1))
    assert e.value.line == 2


def test_bench_errors_are_bench_errors_with_the_cli_message(tmp_path, multi_obstacle):
    path = scene_path("multi_obstacle.yaml")
    with pytest.raises(posh.BenchError) as e:
        posh.bench([multi_obstacle], planners=["POSH", "Nope"], runs=1)
    assert "posh bench: " + str(e.value) + "\n" == cli_error(
        "bench", "--scenes", path, "--planners", "POSH,Nope", "--runs", 1, "--no-config")
    with pytest.raises(posh.BenchError, match="no selected planner has a parameter 'bogus'"):
        posh.bench([multi_obstacle], planners=["POSH"], runs=1, params={"bogus": 1})
    config = tmp_path / "bench.yaml"
    config.write_text("shared:\n  safety_distance: 0.5\nPOSH:\n  chains: 999\n")
    with pytest.raises(posh.BenchError) as e:
        posh.bench([multi_obstacle], planners=["POSH"], runs=1, config=config)
    assert str(e.value).startswith(str(config) + ":4: ")
    assert "posh bench: " + str(e.value) + "\n" == cli_error(
        "bench", "--scenes", path, "--planners", "POSH", "--runs", 1, "--config", config)
    with pytest.raises(posh.BenchError, match="two scenes are named"):
        posh.bench([multi_obstacle, multi_obstacle], planners=["POSH"], runs=1)
    with pytest.raises(posh.ParameterError, match="runs"):
        posh.bench([multi_obstacle], runs=0)


def test_merge_errors(tmp_path):
    path = scene_path("multi_obstacle.yaml")
    common = ["bench", "--scenes", path, "--planners", "POSH", "--runs", 3, "--budget", 0.5,
              "--no-config", "--quiet"]
    shards = []
    for k in range(3):
        shards.append(tmp_path / ("s%d.json" % k))
        cli(*common, "--shard", "%d/3" % k, "--json", shards[-1])
    with pytest.raises(posh.BenchError, match="2 of 3 episodes: 1 missing"):
        posh.merge_shards(shards[:2])
    with pytest.raises(posh.BenchError, match="is also in"):
        posh.merge_shards([shards[0], shards[1], shards[2], shards[1]])
    plain = tmp_path / "plain.json"
    cli(*common, "--json", plain)
    with pytest.raises(posh.BenchError, match="not a shard file"):
        posh.merge_shards([plain])
    other = tmp_path / "other.json"
    cli(*common[:-4], "--budget", 0.4, "--no-config", "--quiet", "--shard", "0/3", "--json", other)
    with pytest.raises(posh.BenchError, match="another campaign"):
        posh.merge_shards([shards[1], shards[2], other])
    broken = json.loads(shards[0].read_text())
    broken["episodes"][0]["metrics"]["steps"] = "many"
    with pytest.raises(posh.BenchError, match="steps must be an integer"):
        posh.merge_shards([json.dumps(broken)])
    err = cli_error("bench", "merge", shards[0], shards[1], "--json", tmp_path / "m.json")
    assert "missing" in err
    err = cli_error(*common, "--shard", "3/3", "--json", tmp_path / "x.json")
    assert "--shard K/N needs 0 <= K < N" in err
