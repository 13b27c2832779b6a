// posh._posh (docs/design.md §14): the C++ side of the Python module posh, which
// python/posh/__init__.py wraps. Every call goes to the library code the `posh` CLI runs (scene
// loader, bench::planOnce, online::runEpisode, bench::runBenchmark, bench::mergeShards) and
// returns what the CLI writes (its JSON text), so the Python results are the CLI's by
// construction. The GIL is released while planning, running and merging.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/util/Console.h>

#include "CliUtil.h"
#include "posh/bench/BenchConfig.h"
#include "posh/bench/Benchmark.h"
#include "posh/bench/EpisodeJson.h"
#include "posh/bench/PlanOnce.h"
#include "posh/bench/Report.h"
#include "posh/bench/Shards.h"
#include "posh/online/Episode.h"
#include "posh/planners/PlannerRegistry.h"
#include "posh/scene/DynamicScene.h"
#include "posh/scene/RouteGenerator.h"
#include "posh/scene/SceneFamilies.h"
#include "posh/scene/SceneLoader.h"
#include "posh/scene/TrackScene.h"

namespace py = pybind11;
using namespace posh;

namespace {

using ScenePtr = std::shared_ptr<const scene::Scene>;
using Params = std::map<std::string, std::string>;

// Sets the Python error: class `name` of posh._errors with the message (and attributes).
void raise(const char* name, const std::string& message, py::dict attributes = {}) {
  py::object cls = py::module_::import("posh._errors").attr(name);
  py::object error = cls(message);
  for (const auto& [key, value] : attributes) py::setattr(error, key, value);
  PyErr_SetObject(cls.ptr(), error.ptr());
}

void translate(std::exception_ptr p) {
  try {
    if (p) std::rethrow_exception(p);
  } catch (const scene::SceneError& e) {
    py::dict a;
    a["file"] = e.file();
    a["line"] = e.line();
    a["field"] = e.field();
    raise("SceneError", e.what(), a);
  } catch (const bench::BenchError& e) {
    raise("BenchError", e.what());
  } catch (const std::invalid_argument& e) {
    // Unknown planner, parameter or family, a value out of range: the CLI's messages.
    raise("ParameterError", e.what());
  }
}

double seconds(const char* option, double value) {
  // The CLI's check and message for --time-limit / --budget.
  return apps::parseSeconds(option, py::repr(py::float_(value)).cast<std::string>());
}

ScenePtr share(scene::Scene s) {
  return std::make_shared<const scene::Scene>(std::move(s));
}

py::array_t<double> vec(const scene::Vec3& v, int d) {
  py::array_t<double> a(d);
  for (int k = 0; k < d; ++k) a.mutable_at(k) = v[k];
  return a;
}

py::dict obstacleInfo(const scene::Obstacle& o, int d) {
  py::dict info;
  info["name"] = o.name;
  info["shape"] = std::string(scene::toString(o.shape.kind));
  info["radius"] = o.shape.radius;
  info["size"] = vec(o.shape.size, d);
  info["length"] = o.shape.length;
  std::vector<std::vector<double>> vertices;
  for (const auto& v : o.shape.vertices) vertices.push_back({v.x(), v.y()});
  info["vertices"] = vertices;
  info["moving"] = o.isMoving();
  return info;
}

bench::BenchOptions benchOptions(const std::vector<ScenePtr>& scenes,
                                 const std::vector<std::string>& planners, int runs,
                                 std::uint64_t first_run,
                                 const std::vector<std::pair<std::string, std::string>>& params,
                                 const std::string& config_text, const std::string& config_name,
                                 unsigned threads, double budget) {
  bench::BenchOptions o;
  o.scenes = scenes;
  o.planners = planners;
  o.runs = runs;
  o.first_run = first_run;
  o.parameters = params;
  if (!config_text.empty()) o.config = bench::parseBenchConfig(config_text, config_name);
  o.threads = threads;
  o.budget = seconds("budget", budget);
  return o;
}

}  // namespace

PYBIND11_MODULE(_posh, m) {
  m.doc() = "C++ core of the posh module (use the posh package)";
  py::register_exception_translator(&translate);
  // As the CLI's bench: OMPL's messages off (the results report what matters).
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);

  py::class_<scene::Scene, std::shared_ptr<scene::Scene>>(m, "Scene")
      .def_property_readonly("name", [](const scene::Scene& s) { return s.name; })
      .def_property_readonly("source_file", [](const scene::Scene& s) { return s.source_file; })
      .def_property_readonly("dimension", &scene::Scene::dimension)
      .def_property_readonly("start",
                             [](const scene::Scene& s) { return vec(s.start, s.dimension()); })
      .def_property_readonly("goal",
                             [](const scene::Scene& s) { return vec(s.goal, s.dimension()); })
      .def_property_readonly("robot_radius", [](const scene::Scene& s) { return s.robot.radius; })
      .def_property_readonly("robot_max_speed",
                             [](const scene::Scene& s) { return s.robot.max_speed; })
      .def_property_readonly("workspace",
                             [](const scene::Scene& s) {
                               return py::make_tuple(vec(s.workspace.lower, s.dimension()),
                                                     vec(s.workspace.upper, s.dimension()));
                             })
      .def_property_readonly("horizon", [](const scene::Scene& s) { return s.horizon.duration; })
      .def_property_readonly("dt", [](const scene::Scene& s) { return s.horizon.dt; })
      .def_property_readonly("seed", [](const scene::Scene& s) { return s.seed; })
      .def_property_readonly("obstacles",
                             [](const scene::Scene& s) {
                               py::list out;
                               for (const auto& o : s.obstacles)
                                 out.append(obstacleInfo(o, s.dimension()));
                               return out;
                             })
      .def("to_yaml", [](const scene::Scene& s) { return scene::toYaml(s); })
      .def("describe", [](const scene::Scene& s) { return scene::describe(s); });

  m.def("load_scene", [](const std::string& path) {
    return std::const_pointer_cast<scene::Scene>(share(scene::loadScene(path)));
  });
  m.def("parse_scene", [](const std::string& text, const std::string& file) {
    scene::Scene s = scene::parseScene(text, file);
    // A scene read back from a file's YAML (a pickle) keeps the file: its map is found from it.
    if (s.source_file.empty() && !file.empty() && file.front() != '<') s.source_file = file;
    return std::const_pointer_cast<scene::Scene>(share(std::move(s)));
  });
  m.def("generate", [](const std::string& family, std::uint64_t seed) {
    scene::Scene s = scene::generateFamilyScene(family, seed);
    scene::validateScene(s);
    return std::const_pointer_cast<scene::Scene>(share(std::move(s)));
  });
  m.def("generate_route", [](std::uint64_t seed, double length) {
    return std::const_pointer_cast<scene::Scene>(share(scene::generateRoute(seed, length)));
  });
  m.def("families", &scene::sceneFamilies);
  m.def("planner_names", &planners::plannerNames);
  // A planner's parameters and their default values, as OMPL reports them (posh params).
  m.def("planner_parameters", [](const std::string& name) {
    auto space = std::make_shared<ompl::base::RealVectorStateSpace>(2);
    space->setBounds(0.0, 1.0);
    auto si = std::make_shared<ompl::base::SpaceInformation>(space);
    std::map<std::string, std::string> values;
    planners::allocatePlanner(name, si)->params().getParams(values);
    return values;
  });

  m.def(
      "obstacle_poses",
      [](std::shared_ptr<scene::Scene> s, double t, std::uint64_t run) {
        scene::DynamicScene dyn(s, run);
        py::list out;
        for (std::size_t i = 0; i < s->obstacles.size(); ++i) {
          const scene::ObstaclePose pose = dyn.pose(i, t);
          py::array_t<double> rotation({3, 3});
          for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) rotation.mutable_at(r, c) = pose.rotation(r, c);
          out.append(py::make_tuple(vec(pose.translation, 3), rotation, dyn.present(i, t)));
        }
        return out;
      },
      py::arg("scene"), py::arg("t"), py::arg("run") = 0);

  m.def("parse_track_columns", &scene::parseTrackColumns);
  m.def("import_tracks", [](const scene::TrackSceneOptions& options) {
    scene::TrackReport report;
    scene::Scene s = scene::importTrackScene(options, report);
    return py::make_tuple(std::const_pointer_cast<scene::Scene>(share(std::move(s))),
                          report.summary());
  });
  py::class_<scene::TrackSceneOptions>(m, "TrackSceneOptions")
      .def(py::init<>())
      .def_readwrite("file", &scene::TrackSceneOptions::file)
      .def_readwrite("name", &scene::TrackSceneOptions::name)
      .def_readwrite("fps", &scene::TrackSceneOptions::fps)
      .def_readwrite("radius", &scene::TrackSceneOptions::radius)
      .def_readwrite("robot_radius", &scene::TrackSceneOptions::robot_radius)
      .def_readwrite("robot_speed", &scene::TrackSceneOptions::robot_speed)
      .def_readwrite("dt", &scene::TrackSceneOptions::dt)
      .def_readwrite("window", &scene::TrackSceneOptions::window)
      .def_readwrite("transform", &scene::TrackSceneOptions::transform)
      .def_readwrite("map", &scene::TrackSceneOptions::map)
      .def_readwrite("output", &scene::TrackSceneOptions::output)
      .def_readwrite("start", &scene::TrackSceneOptions::start)
      .def_readwrite("goal", &scene::TrackSceneOptions::goal)
      .def_readwrite("columns", &scene::TrackSceneOptions::columns);

  m.def("plan_json", [](std::shared_ptr<scene::Scene> s, const std::string& planner,
                        const Params& params, double time_limit) {
    bench::PlanRequest request;
    request.planner = planner;
    request.parameters = params;
    request.time_limit = seconds("time_limit", time_limit);
    py::gil_scoped_release release;
    return bench::planJson(bench::planOnce(s, request));
  });

  m.def("run_json", [](std::shared_ptr<scene::Scene> s, const std::string& planner,
                       std::uint64_t seed, const Params& params, double budget) {
    online::EpisodeOptions options;
    options.planner = planner;
    options.parameters = params;
    options.run = seed;
    options.budget = seconds("budget", budget);
    options.record = true;  // as posh run --json: the steps' records
    py::gil_scoped_release release;
    return bench::episodeJson(online::runEpisode(s, options));
  });

  m.def("bench_json",
        [](const std::vector<std::shared_ptr<scene::Scene>>& scenes,
           const std::vector<std::string>& planners, int runs, std::uint64_t first_run,
           const std::vector<std::pair<std::string, std::string>>& params,
           const std::string& config_text, const std::string& config_name, unsigned threads,
           double budget, std::size_t shard_index, std::size_t shard_count, bool as_shard) {
          std::vector<ScenePtr> shared(scenes.begin(), scenes.end());
          bench::BenchOptions o = benchOptions(shared, planners, runs, first_run, params,
                                               config_text, config_name, threads, budget);
          o.shard_index = shard_index;
          o.shard_count = shard_count;
          py::gil_scoped_release release;
          const bench::BenchResult r = bench::runBenchmark(o);
          // A shard alone cannot be aggregated: it is written for merging.
          return as_shard ? bench::toShardJson(r) : bench::toJson(r);
        });

  // Checks a campaign before any episode runs; returns its episode count.
  m.def("bench_check",
        [](const std::vector<std::shared_ptr<scene::Scene>>& scenes,
           const std::vector<std::string>& planners, int runs, std::uint64_t first_run,
           const std::vector<std::pair<std::string, std::string>>& params,
           const std::string& config_text, const std::string& config_name, double budget) {
          std::vector<ScenePtr> shared(scenes.begin(), scenes.end());
          bench::BenchOptions o = benchOptions(shared, planners, runs, first_run, params,
                                               config_text, config_name, 1, budget);
          if (o.scenes.empty()) throw bench::BenchError("no scenes");
          if (runs < 1) throw bench::BenchError("runs must be >= 1");
          return bench::resolvePlanners(o).size() * o.scenes.size() *
                 static_cast<std::size_t>(runs);
        });

  m.def("merge_json", [](const std::vector<std::pair<std::string, std::string>>& named) {
    std::vector<bench::ShardText> shards;
    for (const auto& [name, text] : named) shards.push_back({name, text});
    py::gil_scoped_release release;
    return bench::toJson(bench::mergeShards(shards));
  });
}
