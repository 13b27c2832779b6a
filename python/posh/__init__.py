"""POSH from Python: scenes, planning once, online episodes and Monte-Carlo benchmarks.

Every function calls the C++ code the ``posh`` command-line tool runs and returns what it
writes with ``--json``, so results equal the CLI's (apart from timing fields). Errors are
posh.SceneError, posh.ParameterError and posh.BenchError with the CLI's messages. The GIL is
released while planning, so threads can plan in parallel.

    import posh
    scene = posh.load_scene("scenes/narrow_passage.yaml")
    plan = posh.plan(scene, planner="POSH", params={"chains": 4}, time_limit=1.0)
    episode = posh.run(scene, planner="POSH", seed=0, budget=0.5)
    table = posh.bench(scenes=[scene], planners=["POSH", "GPMP2"], runs=4)
"""

import json as _json
import numbers as _numbers
import os as _os

from ._errors import BenchError, ParameterError, PoshError, SceneError
from . import _posh

__all__ = [
    "Scene", "load_scene", "scene_from_yaml", "generate", "families", "import_tracks",
    "planners", "parameters", "plan", "run", "bench", "merge_shards", "PlanResult", "RunResult",
    "PoshError", "SceneError", "ParameterError", "BenchError",
]

Scene = _posh.Scene


def _scene_reduce(scene):
    # Pickled as its YAML (Dask sends scenes to workers this way); a map is found again from
    # the scene's file name, as the loader resolves it.
    return (scene_from_yaml, (scene.to_yaml(), scene.source_file or "<pickle>"))


Scene.__reduce__ = _scene_reduce
Scene.__repr__ = lambda self: "<posh.Scene " + self.describe() + ">"
Scene.obstacle_poses = lambda self, t, run=0: _posh.obstacle_poses(self, float(t), int(run))
Scene.obstacle_poses.__doc__ = (
    "[(translation (3,), rotation (3, 3), present)] of every obstacle at time t [s] in "
    "Monte-Carlo run `run` (the world of posh.run's seed).")


def load_scene(path):
    """Reads and validates a scene file (YAML). Raises SceneError naming file, line, field."""
    return _posh.load_scene(_os.fspath(path))


def scene_from_yaml(text, file="<string>"):
    """A scene from YAML text (Scene.to_yaml()'s output); `file` names it in errors and is
    where a map reference is resolved from."""
    return _posh.parse_scene(text, file)


def families():
    """The generated scene families: ["forest", "passage", "crossing"]."""
    return list(_posh.families())


def generate(family, seed, length=None):
    """The scene `posh scene FAMILY --seed SEED` writes (forest, passage, crossing, route);
    for route, length= is `--length` (metres start to goal, default 50)."""
    _check_int("seed", seed, 0)
    if length is not None:
        if str(family) != "route":
            raise ParameterError("length= is for the route family only, not " + str(family))
        return _posh.generate_route(int(seed), float(length))
    return _posh.generate(str(family), int(seed))


def import_tracks(path, fps, radius, start, goal, window=None, transform=None, map=None,
                  name="tracks", robot_radius=0.3, robot_speed=1.5, dt=0.5, output=None,
                  columns=None):
    """The scene `posh scene import-tracks` makes from a track file (frame id x y per line,
    further columns ignored): one circle of `radius` per person, times frame / fps [s].
    window=(t0, t1) keeps part of the recording; transform=(scale, rotation, tx, ty); map= a
    map_server YAML (referred to relative to `output`, the file the scene will be written to,
    or the current folder); columns= another layout, as --columns ('frame id x z y vx vz vy')."""
    o = _posh.TrackSceneOptions()
    o.file = _os.fspath(path)
    o.name = str(name)
    o.fps = float(fps)
    o.radius = float(radius)
    o.robot_radius = float(robot_radius)
    o.robot_speed = float(robot_speed)
    o.dt = float(dt)
    o.start = [float(v) for v in _pair("start", start)]
    o.goal = [float(v) for v in _pair("goal", goal)]
    if window is not None:
        o.window = tuple(float(v) for v in _pair("window", window))
    if transform is not None:
        t = [float(v) for v in transform]
        if len(t) != 4:
            raise ParameterError("transform must be (scale, rotation, tx, ty)")
        o.transform = t
    if map is not None:
        o.map = _os.fspath(map)
    if output is not None:
        o.output = _os.fspath(output)
    if columns is not None:
        try:
            o.columns = _posh.parse_track_columns(str(columns))
        except ValueError as e:
            raise ParameterError("columns: " + str(e)) from None
    scene, _summary = _posh.import_tracks(o)
    return scene


def planners():
    """The planner names posh.plan, posh.run and posh.bench accept."""
    return list(_posh.planner_names())


def parameters(planner="POSH"):
    """{name: default value (text)} of a planner's parameters: the keys `params` takes."""
    return dict(_posh.planner_parameters(str(planner)))


# ---- planning --------------------------------------------------------------------------------

class PlanResult:
    """posh.plan's result: the fields of `posh plan --json` as attributes; .path is an array
    with one row per state; .json the whole dict."""

    def __init__(self, data):
        self.json = data
        self.scene = data["scene"]
        self.planner = data["planner"]
        self.status = data["status"]
        self.cost = _number(data["cost"])
        self.collision_free = data["collision_free"]
        self.iterations = data["iterations"]
        self.time_ms = data["time_ms"]
        width = len(data["path"][0]) if data["path"] else 2
        self.path = _numpy().array(data["path"], dtype=float).reshape(-1, width)

    def __repr__(self):
        return "<posh.PlanResult %s %s: %s, cost %g, %d states>" % (
            self.scene, self.planner, self.status, self.cost, len(self.path))


class RunResult:
    """posh.run's result: .success, .collided; .metrics the scalar fields of `posh run --json`
    (a dict); .trajectory an array of rows (t, x, y, z, in_collision); .steps one dict per
    control step (the JSON's steps_detail); .json the whole dict."""

    def __init__(self, data):
        self.json = data
        self.metrics = {k: v for k, v in data.items() if k not in ("trajectory", "steps_detail")}
        self.success = data["success"]
        self.collided = data["collided"]
        self.trajectory = _numpy().array(data["trajectory"], dtype=float).reshape(-1, 5)
        self.steps = data["steps_detail"]

    def __repr__(self):
        return "<posh.RunResult %s %s run %d: %s>" % (
            self.metrics["scene"], self.metrics["planner"], self.metrics["run"],
            "success" if self.success else "collided" if self.collided else "goal missed")


def plan(scene, planner="POSH", params=None, time_limit=1.0):
    """Plans once at t = 0, as `posh plan SCENE --planner P --set k=v --time-limit T`."""
    text = _posh.plan_json(_scene(scene), str(planner), _params(params), _seconds(time_limit))
    return PlanResult(_json.loads(text))


def run(scene, planner="POSH", seed=0, params=None, budget=0.5):
    """One online episode, as `posh run SCENE --planner P --seed S --budget B --set k=v`."""
    _check_int("seed", seed, 0)
    text = _posh.run_json(_scene(scene), str(planner), int(seed), _params(params),
                          _seconds(budget))
    return RunResult(_json.loads(text))


# ---- benchmarks ------------------------------------------------------------------------------

def bench(scenes, planners=("POSH", "GPMP2", "GPMPGraph"), runs=10, first_run=0, params=None,
          config=None, threads=1, budget=0.5):
    """The Monte-Carlo benchmark `posh bench` runs: every scene x planner x run episode.
    Returns the dict `posh bench --json` writes. scenes: Scene objects or scene files;
    params: {"key": v} for every planner that has the parameter, {"PLANNER.key": v} for one;
    config: a settings file as config/bench.yaml (None: no settings file, as --no-config)."""
    c = _campaign(scenes, planners, runs, first_run, params, config, budget)
    _check_int("threads", threads, 1)
    text = _posh.bench_json(c["scenes"], c["planners"], c["runs"], c["first_run"], c["params"],
                            c["config_text"], c["config_name"], int(threads), c["budget"], 0, 1,
                            False)
    return _json.loads(text)


def merge_shards(shards):
    """Merges shard files (paths) or shard texts of one campaign (`posh bench --shard K/N
    --json`) into the dict the unsharded run's --json holds, as `posh bench merge`."""
    named = []
    for i, s in enumerate(shards):
        if isinstance(s, (bytes, str)) and s.lstrip()[:1] in ("{", b"{"):
            named.append(("<shard %d>" % i, s if isinstance(s, str) else s.decode()))
        else:
            with open(_os.fspath(s), encoding="utf-8") as f:
                named.append((_os.fspath(s), f.read()))
    return _json.loads(_posh.merge_json(named))


# ---- helpers (also used by posh.distributed) --------------------------------------------------

def _campaign(scenes, planners, runs, first_run, params, config, budget):
    """Checks a campaign as posh bench does before its first episode; the arguments of
    _posh.bench_json and the episode count."""
    if isinstance(scenes, (str, bytes, _os.PathLike, Scene)):
        scenes = [scenes]
    scene_list = [_scene(s) for s in scenes]
    if isinstance(planners, str):
        planners = [p for p in planners.split(",") if p]
    planner_list = [str(p) for p in planners]
    _check_int("runs", runs, 1)
    _check_int("first_run", first_run, 0)
    config_text, config_name = "", ""
    if config is not None:
        config_name = _os.fspath(config)
        try:
            with open(config_name, encoding="utf-8") as f:
                config_text = f.read()
        except OSError as e:
            raise BenchError("cannot read " + config_name + ": " + e.strerror) from None
        if not config_text.strip():
            config_text = "{}"
    param_list = list(_params(params).items())
    c = dict(scenes=scene_list, planners=planner_list, runs=int(runs),
             first_run=int(first_run), params=param_list, config_text=config_text,
             config_name=config_name, budget=_seconds(budget))
    c["episodes"] = _posh.bench_check(c["scenes"], c["planners"], c["runs"], c["first_run"],
                                      c["params"], c["config_text"], c["config_name"],
                                      c["budget"])
    return c


def _scene(s):
    if isinstance(s, Scene):
        return s
    if isinstance(s, (str, bytes, _os.PathLike)):
        return load_scene(_os.fsdecode(s))
    raise ParameterError("a scene must be a posh.Scene or a scene file, got %r" % (s,))


def _param_text(v):
    if isinstance(v, bool):
        return "1" if v else "0"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def _params(params):
    if params is None:
        return {}
    if not isinstance(params, dict):
        raise ParameterError("params must be a dict of parameter name -> value")
    return {str(k): _param_text(v) for k, v in params.items()}


def _seconds(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        raise ParameterError("a time in seconds must be a number, got %r" % (v,)) from None


def _check_int(name, v, lo):
    if isinstance(v, bool) or not isinstance(v, _numbers.Integral) or v < lo:
        raise ParameterError("%s must be an integer >= %d, got %r" % (name, lo, v))


def _pair(name, v):
    v = list(v)
    if len(v) != 2:
        raise ParameterError(name + " must be two numbers")
    return v


def _numpy():
    # Imported when an array is made, so that `import posh` works without numpy (an
    # interpreter other than the one with Debian's python3-numpy, e.g. a pyenv python3).
    import numpy
    return numpy


def _number(v):
    return float("inf") if v is None else float(v)
