// posh plan SCENE --planner NAME [--set key=value ...] [--json FILE] [--svg FILE]
#include <algorithm>
#include <chrono>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <memory>

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include "CliUtil.h"
#include "Commands.h"
#include "posh/ompl_bridge/OmplScene.h"
#include "posh/planners/GraphPlanner.h"
#include "posh/planners/PlannerRegistry.h"
#include "posh/scene/SceneLoader.h"
#include "posh/util/JsonWriter.h"
#include "posh/viz/SceneDrawing.h"

namespace posh::apps {

namespace ob = ompl::base;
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

// Smallest clearance [m] along the path at the scene's current time, sampled every 1 cm (every
// length / 2e6 on paths longer than 20 km, so that a path across a 1e6 m workspace is checked
// in bounded time). Clearance is L-Lipschitz along the path (L = the checker's
// clearanceLipschitz(), sqrt(2) with an occupancy map): from a sample with clearance c, the next
// (c - worst) / (L spacing) samples cannot be below the smallest value seen so far, so they are
// skipped without changing the result (the distance to the workspace boundary is 1-Lipschitz,
// so the same bound holds for it).
double pathClearance(const og::PathGeometric& path,
                     const ompl_bridge::SceneValidityChecker& checker) {
  constexpr double kSpacing = 0.01;    // [m]
  constexpr double kMaxSamples = 2e6;  // per path
  const int d = checker.dynamicScene().scene().dimension();
  const double spacing = std::max(kSpacing, path.length() / kMaxSamples);
  double worst = std::numeric_limits<double>::infinity();
  const double t = checker.dynamicScene().time();
  for (std::size_t i = 0; i + 1 < path.getStateCount(); ++i) {
    const scene::Vec3 a = ompl_bridge::toPosition(path.getState(i), d);
    const scene::Vec3 b = ompl_bridge::toPosition(path.getState(i + 1), d);
    const double length = (b - a).norm();
    const long samples = std::max(1L, static_cast<long>(length / spacing));
    const double step = length / static_cast<double>(samples);
    for (long k = 0; k <= samples;) {
      const scene::Vec3 p = a + (b - a) * (static_cast<double>(k) / static_cast<double>(samples));
      double c = checker.clearanceAt(p, t);
      if (!checker.dynamicScene().scene().workspace.contains(p)) c = std::min(c, -1.0);
      worst = std::min(worst, c);
      // The skip bound also needs the distance to the workspace boundary (leaving it counts).
      double room = c;
      const auto& ws = checker.dynamicScene().scene().workspace;
      for (int k2 = 0; k2 < d; ++k2) {
        room = std::min({room, p[k2] - ws.lower[k2], ws.upper[k2] - p[k2]});
      }
      const double skip = step > 0.0 ? (room - worst) / (checker.clearanceLipschitz() * step) : 0.0;
      k += skip >= 1.0 ? static_cast<long>(std::min(skip, 1e12)) : 1;
    }
  }
  return worst;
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
  auto dyn = std::make_shared<scene::DynamicScene>(sc);
  const ob::SpaceInformationPtr si = ompl_bridge::makeSpaceInformation(dyn);
  ob::PlannerPtr planner;
  try {
    planner = planners::allocatePlanner(o.planner, si);
    planners::applyParameters(*planner, o.parameters);
  } catch (const std::invalid_argument& e) {
    std::cerr << "posh plan: " << e.what() << "\n";
    return 2;
  }
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<> start(si), goal(si);
  ompl_bridge::fromPosition(sc->start, sc->dimension(), start.get());
  ompl_bridge::fromPosition(sc->goal, sc->dimension(), goal.get());
  pdef->setStartAndGoalStates(start, goal, 0.05);
  planner->setProblemDefinition(pdef);
  planner->setup();

  const auto t0 = std::chrono::steady_clock::now();
  const ob::PlannerStatus status = planner->solve(o.time_limit);
  const double time_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

  const auto* gp = dynamic_cast<const planners::GraphPlanner*>(planner.get());
  const auto& checker =
      dynamic_cast<const ompl_bridge::SceneValidityChecker&>(*si->getStateValidityChecker());
  std::shared_ptr<og::PathGeometric> path;
  if (pdef->hasSolution()) {
    path = std::dynamic_pointer_cast<og::PathGeometric>(pdef->getSolutionPath());
  }
  const double clearance = path ? pathClearance(*path, checker) : -1.0;
  const bool collision_free = path && clearance >= 0.0;
  const int iterations = gp ? gp->lastSummary().iterations : 0;
  double cost = std::numeric_limits<double>::infinity();
  if (gp && gp->trajectoryGraph() && !gp->trajectoryGraph()->best().nodes.empty()) {
    cost = gp->trajectoryGraph()->best().cost;
  } else if (path) {
    cost = path->length();
  }

  std::cout << std::fixed << std::setprecision(3);
  std::cout << "scene:          " << sc->name << "\n"
            << "planner:        " << planner->getName() << "\n"
            << "status:         " << status.asString() << "\n"
            << "cost:           " << cost << (gp ? " (graph objective)" : " (path length, m)")
            << "\n"
            << "collision_free: " << (collision_free ? "yes" : "no")
            << (path ? " (min clearance " + std::to_string(clearance) + " m)" : std::string())
            << "\n"
            << "iterations:     " << iterations << "\n"
            << "time_ms:        " << time_ms << "\n";
  if (gp) std::cout << "lm:             " << gp->lastSummary().report() << "\n";
  if (path)
    std::cout << "path:           " << path->getStateCount() << " states, length " << path->length()
              << " m\n";

  if (!o.json.empty()) {
    util::JsonWriter j;
    j.beginObject();
    j.key("scene").value(sc->name);
    j.key("planner").value(planner->getName());
    j.key("status").value(status.asString());
    j.key("cost").value(cost);
    j.key("collision_free").value(collision_free);
    j.key("iterations").value(iterations);
    j.key("time_ms").value(time_ms);
    j.key("path").beginArray();
    if (path) {
      for (std::size_t i = 0; i < path->getStateCount(); ++i) {
        const scene::Vec3 p = ompl_bridge::toPosition(path->getState(i), sc->dimension());
        j.beginArray();
        for (int k = 0; k < sc->dimension(); ++k) j.value(p[k]);
        j.endArray();
      }
    }
    j.endArray();
    j.endObject();
    writeFile(o.json, j.str() + "\n");
    std::cout << "json:           " << o.json << "\n";
  }
  if (!o.svg.empty()) {
    drawPlan(o.svg, *dyn, path.get(), gp, sc->name + " - " + planner->getName());
    std::cout << "svg:            " << o.svg << "\n";
  }
  return path ? 0 : 1;
}

}  // namespace posh::apps
