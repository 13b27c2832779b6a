// The check of a returned path against POSH's own motion validator (docs/design.md §11), the two
// ways the graph planners can do it, on the same paths (Release, one core):
//   taskset -c 0 build/perf_path_check --benchmark_min_time=1
//
// - BM_PathCheckValidSegments: SceneMotionValidator::validSegments over the whole polyline (one
//   distance query certifies a ball of position and time, reused across segment ends), what
//   GraphPlanner's path check uses with this validator.
// - BM_PathCheckPerSegment: si->checkMotion segment by segment, what it does with any other
//   validator (and for the first segment validSegments does not certify).
//
// The paths: POSH's first plan at t = 0 (prediction none) on every scenes/forest_*.yaml, checked
// at the scene's time 0; each iteration checks all of them, so the time per iteration divided by
// the counter `paths` is the mean per check of a forest plan. Both walks must accept every path
// (the counter `accepted` equals `paths`), or the comparison would time different work.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/util/Console.h>

#include "posh/ompl_bridge/OmplScene.h"
#include "posh/planners/PlannerRegistry.h"
#include "posh/scene/SceneLoader.h"

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

struct CheckedPath {
  ob::SpaceInformationPtr si;
  std::shared_ptr<og::PathGeometric> path;
  std::vector<posh::scene::Vec3> points;
  int dimension = 2;
};

std::vector<std::string> forestScenes() {
  std::vector<std::string> out;
  for (const auto& e :
       std::filesystem::directory_iterator(std::string(POSH_SOURCE_DIR) + "/scenes")) {
    const std::string name = e.path().filename().string();
    if (name.rfind("forest_", 0) == 0 && e.path().extension() == ".yaml")
      out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

const std::vector<CheckedPath>& forestPaths() {
  static const std::vector<CheckedPath> paths = [] {
    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
    std::vector<CheckedPath> out;
    for (const std::string& file : forestScenes()) {
      auto scene = std::make_shared<const posh::scene::Scene>(posh::scene::loadScene(file));
      auto dyn = std::make_shared<posh::scene::DynamicScene>(scene);
      CheckedPath c;
      c.dimension = scene->dimension();
      c.si = posh::ompl_bridge::makeSpaceInformation(dyn);
      auto pdef = std::make_shared<ob::ProblemDefinition>(c.si);
      ob::ScopedState<> start(c.si), goal(c.si);
      posh::ompl_bridge::fromPosition(scene->start, c.dimension, start.get());
      posh::ompl_bridge::fromPosition(scene->goal, c.dimension, goal.get());
      pdef->setStartAndGoalStates(start, goal, 0.05);  // as perf_planners
      auto planner = posh::planners::allocatePlanner("POSH", c.si);
      posh::planners::applyParameters(*planner, {{"prediction", "none"}});
      planner->setProblemDefinition(pdef);
      planner->setup();
      if (planner->solve(5.0) != ob::PlannerStatus::EXACT_SOLUTION) continue;
      c.path = std::dynamic_pointer_cast<og::PathGeometric>(pdef->getSolutionPath());
      for (std::size_t i = 0; i < c.path->getStateCount(); ++i)
        c.points.push_back(posh::ompl_bridge::toPosition(c.path->getState(i), c.dimension));
      out.push_back(std::move(c));
    }
    return out;
  }();
  return paths;
}

void BM_PathCheckValidSegments(benchmark::State& st) {
  const auto& paths = forestPaths();
  int accepted = 0;
  for (auto _ : st) {
    accepted = 0;
    for (const CheckedPath& c : paths) {
      const auto* mv = dynamic_cast<const posh::ompl_bridge::SceneMotionValidator*>(
          c.si->getMotionValidator().get());
      const std::size_t valid = mv->validSegments(c.points, mv->sceneTime());
      accepted += valid + 1 == c.points.size() ? 1 : 0;
    }
    benchmark::DoNotOptimize(accepted);
  }
  st.counters["paths"] = static_cast<double>(paths.size());
  st.counters["accepted"] = accepted;
}
BENCHMARK(BM_PathCheckValidSegments)->Unit(benchmark::kMillisecond);

void BM_PathCheckPerSegment(benchmark::State& st) {
  const auto& paths = forestPaths();
  int accepted = 0;
  for (auto _ : st) {
    accepted = 0;
    for (const CheckedPath& c : paths) {
      bool all = true;
      for (std::size_t i = 0; all && i + 1 < c.path->getStateCount(); ++i)
        all = c.si->checkMotion(c.path->getState(i), c.path->getState(i + 1));
      accepted += all ? 1 : 0;
    }
    benchmark::DoNotOptimize(accepted);
  }
  st.counters["paths"] = static_cast<double>(paths.size());
  st.counters["accepted"] = accepted;
}
BENCHMARK(BM_PathCheckPerSegment)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
