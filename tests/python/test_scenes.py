"""Scenes from Python: loading, generating, importing tracks, YAML and pickle round trips, all
equal to what the CLI writes."""

import glob
import os
import pickle

import numpy as np
import pytest

import posh
from conftest import SOURCE_DIR, cli, scene_path


def committed_scenes():
    return sorted(glob.glob(os.path.join(SOURCE_DIR, "scenes", "**", "*.yaml"), recursive=True))


@pytest.mark.parametrize("path", [p for p in committed_scenes() if "/maps/" not in p],
                         ids=os.path.basename)
def test_committed_scene_round_trips_through_yaml(path):
    scene = posh.load_scene(path)
    again = posh.scene_from_yaml(scene.to_yaml(), path)
    assert again.to_yaml() == scene.to_yaml()
    assert again.name == scene.name and again.dimension == scene.dimension
    np.testing.assert_array_equal(again.start, scene.start)
    assert len(again.obstacles) == len(scene.obstacles)


@pytest.mark.parametrize("family", ["forest", "passage", "crossing"])
def test_generate_equals_the_cli_and_round_trips(family):
    scene = posh.generate(family, 7)
    _, out, _ = cli("scene", family, "--seed", 7)
    assert scene.to_yaml() == posh.scene_from_yaml(out).to_yaml()
    assert posh.scene_from_yaml(scene.to_yaml()).to_yaml() == scene.to_yaml()
    assert posh.families() == ["forest", "passage", "crossing", "route"]


def test_pickle_keeps_the_scene(multi_obstacle):
    again = pickle.loads(pickle.dumps(multi_obstacle))
    assert again.to_yaml() == multi_obstacle.to_yaml()


def test_import_tracks_equals_the_cli(tmp_path):
    tracks = scene_path("tracks/building_people.txt")
    out = tmp_path / "rec.yaml"
    cli("scene", "import-tracks", tracks, "--fps", 25, "--radius", 0.3, "--start", 15, 3,
        "--goal", 15, 17, "--window", 10, 40, "--name", "rec", "--output", out)
    scene = posh.import_tracks(tracks, fps=25, radius=0.3, start=(15, 3), goal=(15, 17),
                               window=(10, 40), name="rec")
    assert scene.to_yaml() == posh.load_scene(str(out)).to_yaml()
    assert scene.horizon == 30.0 and scene.name == "rec"


def test_obstacle_poses_follow_the_motion():
    scene = posh.generate("crossing", 3)
    at0 = scene.obstacle_poses(0.0)
    at2 = scene.obstacle_poses(2.0)
    assert len(at0) == len(scene.obstacles)
    moved = [np.linalg.norm(a[0] - b[0]) for a, b in zip(at0, at2)]
    assert max(moved) > 0.5  # crossing obstacles move at >= 0.8 m/s
    centers = [o for o in scene.obstacles]
    assert all(isinstance(o["shape"], str) for o in centers)


def test_import_tracks_on_a_map_gives_the_committed_recording():
    # scenes/tracks/building_recording.yaml was written by the CLI (its first line says how).
    committed = scene_path("tracks/building_recording.yaml")
    scene = posh.import_tracks(scene_path("tracks/building_people.txt"), fps=25, radius=0.3,
                               map=scene_path("maps/building.yaml"), start=(15, 3),
                               goal=(15, 17), name="building_recording", output=committed)
    assert scene.to_yaml() == posh.load_scene(committed).to_yaml()
    with pytest.raises(posh.SceneError, match="is in the map's walls"):
        posh.import_tracks(scene_path("tracks/building_people.txt"), fps=25, radius=0.3,
                           map=scene_path("maps/building.yaml"), start=(0.1, 0.1),
                           goal=(15, 17))


def test_a_scene_on_a_map_survives_pickles():
    scene = posh.load_scene(scene_path("building.yaml"))  # refers to maps/building.yaml
    twice = pickle.loads(pickle.dumps(pickle.loads(pickle.dumps(scene))))
    assert twice.to_yaml() == scene.to_yaml() and twice.source_file == scene.source_file


def test_route_family_equals_the_cli():
    for length in (None, 120):
        args = ["scene", "route", "--seed", "4"] + ([] if length is None else ["--length", str(length)])
        _, text, _ = cli(*args)
        scene = posh.generate("route", 4, length=length)
        assert scene.to_yaml() == posh.scene_from_yaml(text).to_yaml()
    with pytest.raises(posh.ParameterError):
        posh.generate("forest", 1, length=50)
    with pytest.raises(posh.ParameterError):
        posh.generate("route", 1, length=2)
