// posh plan SCENE --planner NAME [--set key=value ...] [--json FILE] [--svg FILE]
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>

#include <ompl/geometric/PathGeometric.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include "CliUtil.h"
#include "Commands.h"
#include "posh/bench/PlanOnce.h"
#include "posh/ompl_bridge/OmplScene.h"
#include "posh/planners/GraphPlanner.h"
#include "posh/scene/SceneLoader.h"
#include "posh/viz/SceneDrawing.h"

namespace posh::apps {

namespace og = ompl::geometric;

namespace {

const char* kPlanUsage =
    "usage: posh plan SCENE [--planner NAME] [--set key=value ...] [--time-limit SECONDS]\n"
    "                 [--seed S] [--json FILE] [--svg FILE] [--verbose]\n"
    "  Plans once at t = 0 and reports status, cost, whether the path is collision-free, LM\n"
    "  iterations and time. --planner defaults to POSH; --time-limit to 5 s.\n"
    "exit codes: 0 a path was found, 1 no path, 2 invalid input\n";

struct PlanOptions {
  std::string scene;
  std::string planner = "POSH";
  std::map<std::string, std::string> parameters;
  double time_limit = 5.0;
  std::uint64_t seed = 1;
  std::string json, svg;
  bool verbose = false;
};

PlanOptions parse(const Args& args) {
  PlanOptions o;
  ArgParser()
      .flag("--verbose", o.verbose)
      .positional([&o](const std::string& a) {
        if (!o.scene.empty()) throw UsageError("plan takes one SCENE");
        o.scene = a;
      })
      .option("--planner", o.planner)
      .option("--set",
              [&o](const std::string& v) { o.parameters.insert(parseAssignment("--set", v)); })
      .option("--time-limit",
              [&o](const std::string& v) { o.time_limit = parseSeconds("--time-limit", v); })
      .option("--seed", o.seed)
      .option("--json", o.json)
      .option("--svg", o.svg)
      .parse(args);
  if (o.scene.empty()) throw UsageError("plan needs a SCENE file");
  requireOutputFolder(o.json);
  requireOutputFolder(o.svg);
  return o;
}

void drawPlan(const std::string& file, const scene::DynamicScene& dyn,
              const og::PathGeometric* path, const planners::GraphPlanner* graph_planner,
              const std::string& title) {
  viz::SvgCanvas canvas = viz::makeCanvas(dyn.scene());
  viz::SceneDrawingOptions options;
  options.title = title;
  viz::drawScene(canvas, dyn, dyn.time(), options);
  const int d = dyn.scene().dimension();
  if (graph_planner && graph_planner->trajectoryGraph()) {
    const auto& g = *graph_planner->trajectoryGraph();
    for (std::size_t e = 0; e < g.topology().edges().size(); ++e) {
      const auto& edge = g.topology().edge(e);
      if (!edge.alive) continue;
      graph::GraphPath single;
      single.nodes = {edge.from, edge.to};
      std::vector<Eigen::Vector2d> pts;
      for (const auto& x : g.densePath(single, 6)) pts.push_back(x.head<2>());
      canvas.polyline(pts, edge.cross ? "stroke=\"#9db7d6\" stroke-width=\"0.8\""
                                      : "stroke=\"#4f7fb8\" stroke-width=\"1\"");
    }
  }
  if (path) {
    std::vector<Eigen::Vector2d> pts;
    for (std::size_t i = 0; i < path->getStateCount(); ++i) {
      pts.push_back(ompl_bridge::toPosition(path->getState(i), d).head<2>());
    }
    canvas.polyline(pts, "stroke=\"#d62728\" stroke-width=\"2.5\"");
  }
  canvas.save(file);
}

}  // namespace

int planCommand(const Args& args) {
  if (!args.empty() && (args[0] == "--help" || args[0] == "-h")) {
    std::cout << kPlanUsage;
    return 0;
  }
  PlanOptions o;
  try {
    o = parse(args);
  } catch (const UsageError& e) {
    std::cerr << "posh plan: " << e.what() << "\n" << kPlanUsage;
    return 2;
  }
  std::shared_ptr<const scene::Scene> sc;
  try {
    sc = std::make_shared<const scene::Scene>(scene::loadScene(o.scene));
  } catch (const scene::SceneError& e) {
    std::cerr << "error " << e.what() << "\n";
    return 2;
  }
  ompl::msg::setLogLevel(o.verbose ? ompl::msg::LOG_INFO : ompl::msg::LOG_WARN);
  ompl::RNG::setSeed(o.seed);
  bench::PlanRequest request;
  request.planner = o.planner;
  request.parameters = o.parameters;
  request.time_limit = o.time_limit;
  bench::PlanOutcome r;
  try {
    r = bench::planOnce(sc, request);
  } catch (const std::invalid_argument& e) {
    std::cerr << "posh plan: " << e.what() << "\n";
    return 2;
  }
  const auto* gp = dynamic_cast<const planners::GraphPlanner*>(r.planner_object.get());
  const auto& path = r.solution;

  std::cout << std::fixed << std::setprecision(3);
  std::cout << "scene:          " << r.scene << "\n"
            << "planner:        " << r.planner << "\n"
            << "status:         " << r.status << "\n"
            << "cost:           " << r.cost << (gp ? " (graph objective)" : " (path length, m)")
            << "\n"
            << "collision_free: " << (r.collision_free ? "yes" : "no")
            << (path ? " (min clearance " + std::to_string(r.clearance) + " m)" : std::string())
            << "\n"
            << "iterations:     " << r.iterations << "\n"
            << "time_ms:        " << r.time_ms << "\n";
  if (gp) std::cout << "lm:             " << r.lm_report << "\n";
  if (path)
    std::cout << "path:           " << path->getStateCount() << " states, length " << path->length()
              << " m\n";

  if (!o.json.empty()) {
    writeFile(o.json, bench::planJson(r));
    std::cout << "json:           " << o.json << "\n";
  }
  if (!o.svg.empty()) {
    drawPlan(o.svg, *r.dynamic_scene, path.get(), gp, r.scene + " - " + r.planner);
    std::cout << "svg:            " << o.svg << "\n";
  }
  return path ? 0 : 1;
}

}  // namespace posh::apps
