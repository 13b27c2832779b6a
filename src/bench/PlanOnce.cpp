#include "posh/bench/PlanOnce.h"

#include <algorithm>
#include <chrono>
#include <limits>

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>

#include "posh/ompl_bridge/OmplScene.h"
#include "posh/planners/GraphPlanner.h"
#include "posh/planners/PlannerRegistry.h"
#include "posh/util/JsonWriter.h"
#include "posh/util/Limits.h"

namespace posh::bench {

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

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

}  // namespace

PlanOutcome planOnce(std::shared_ptr<const scene::Scene> sc, const PlanRequest& request) {
  PlanOutcome o;
  o.scene = sc->name;
  o.dimension = sc->dimension();
  o.dynamic_scene = std::make_shared<scene::DynamicScene>(sc);
  const ob::SpaceInformationPtr si = ompl_bridge::makeSpaceInformation(o.dynamic_scene);
  ob::PlannerPtr planner = planners::allocatePlanner(request.planner, si);
  planners::applyParameters(*planner, request.parameters);
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<> start(si), goal(si);
  ompl_bridge::fromPosition(sc->start, sc->dimension(), start.get());
  ompl_bridge::fromPosition(sc->goal, sc->dimension(), goal.get());
  pdef->setStartAndGoalStates(start, goal, util::kGoalThreshold);
  planner->setProblemDefinition(pdef);
  planner->setup();

  const auto t0 = std::chrono::steady_clock::now();
  const ob::PlannerStatus status = planner->solve(request.time_limit);
  o.time_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

  const auto* gp = dynamic_cast<const planners::GraphPlanner*>(planner.get());
  const auto& checker =
      dynamic_cast<const ompl_bridge::SceneValidityChecker&>(*si->getStateValidityChecker());
  if (pdef->hasSolution()) {
    o.solution = std::dynamic_pointer_cast<og::PathGeometric>(pdef->getSolutionPath());
  }
  o.planner = planner->getName();
  o.status = status.asString();
  o.graph_planner = gp != nullptr;
  o.clearance = o.solution ? pathClearance(*o.solution, checker) : -1.0;
  o.collision_free = o.solution && o.clearance >= 0.0;
  o.iterations = gp ? gp->lastSummary().iterations : 0;
  o.cost = std::numeric_limits<double>::infinity();
  if (gp && gp->trajectoryGraph() && !gp->trajectoryGraph()->best().nodes.empty()) {
    o.cost = gp->trajectoryGraph()->best().cost;
  } else if (o.solution) {
    o.cost = o.solution->length();
  }
  if (gp) o.lm_report = gp->lastSummary().report();
  if (o.solution) {
    for (std::size_t i = 0; i < o.solution->getStateCount(); ++i) {
      o.path.push_back(ompl_bridge::toPosition(o.solution->getState(i), sc->dimension()));
    }
  }
  o.planner_object = std::move(planner);
  return o;
}

std::string planJson(const PlanOutcome& o) {
  util::JsonWriter j;
  j.beginObject();
  j.key("scene").value(o.scene);
  j.key("planner").value(o.planner);
  j.key("status").value(o.status);
  j.key("cost").value(o.cost);
  j.key("collision_free").value(o.collision_free);
  j.key("iterations").value(o.iterations);
  j.key("time_ms").value(o.time_ms);
  j.key("path").beginArray();
  for (const auto& p : o.path) {
    j.beginArray();
    for (int k = 0; k < o.dimension; ++k) j.value(p[k]);
    j.endArray();
  }
  j.endArray();
  j.endObject();
  return j.str() + "\n";
}

}  // namespace posh::bench
