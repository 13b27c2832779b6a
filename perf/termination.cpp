// How far past a short time limit solve() returns: overshoot = wall time of solve() minus the
// limit, for POSH, GPMP2 and GPMPGraph on the committed scenes, at limits of 0.5, 1, 2 and 5 ms.
// A fresh planner per run (set up outside the timing), so every run includes graph
// construction and the solver's symbolic analysis: the part a limit used to be ignored in.
//
//   perf_termination [runs per cell = 50] [scene ...]   (default: every scene in scenes/)
//
// Prints p50 / p99 / max overshoot [ms] per planner and limit over all scenes, and per scene
// with --per-scene. The target is p99 <= 1 ms on an idle machine; the numbers depend on load.
// A second table does the same with validity checkers that are not POSH's own (the clearance
// and isValid-only grid environments of tests/ompl_conventions), as an OMPL app has them.
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/util/Console.h>

#include "ompl_conventions/Environments.h"
#include "posh/ompl_bridge/OmplScene.h"
#include "posh/planners/PlannerRegistry.h"
#include "posh/scene/SceneLoader.h"
#include "posh/util/Limits.h"

namespace ob = ompl::base;

namespace {

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t i =
      std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5));
  return v[i];
}

using Buckets = std::map<std::pair<std::string, double>, std::vector<double>>;

// Overshoot [ms] of one solve() past `limit_ms` on a fresh planner, set up outside the timing.
double overshootMs(const ob::PlannerPtr& planner, double limit_ms) {
  planner->setup();
  const auto t0 = std::chrono::steady_clock::now();
  planner->solve(ob::timedPlannerTerminationCondition(limit_ms * 1e-3));
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return std::max(0.0, ms - limit_ms);
}

void printTable(const char* title, const Buckets& all) {
  std::printf("%s [ms]\n", title);
  std::printf("%-10s %8s %8s %8s %8s\n", "planner", "limit", "p50", "p99", "max");
  for (const auto& [key, v] : all) {
    std::printf("%-10s %8.1f %8.3f %8.3f %8.3f\n", key.first.c_str(), key.second,
                percentile(v, 0.5), percentile(v, 0.99), *std::max_element(v.begin(), v.end()));
  }
}

}  // namespace

int main(int argc, char** argv) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  int runs = 50;
  bool per_scene = false;
  std::vector<std::string> scenes;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--per-scene") {
      per_scene = true;
    } else if (std::isdigit(static_cast<unsigned char>(a[0]))) {
      runs = std::max(1, std::atoi(a.c_str()));
    } else {
      scenes.push_back(a);
    }
  }
  const std::filesystem::path dir = std::filesystem::path(POSH_SOURCE_DIR) / "scenes";
  if (scenes.empty()) {
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      if (entry.path().extension() == ".yaml") scenes.push_back(entry.path().stem().string());
    }
    std::sort(scenes.begin(), scenes.end());
  }
  const std::vector<std::string> planners = {"POSH", "GPMP2", "GPMPGraph"};
  const std::vector<double> limits_ms = {0.5, 1.0, 2.0, 5.0};
  // (planner, limit) -> overshoots [ms] over all scenes
  std::map<std::pair<std::string, double>, std::vector<double>> all;
  for (const auto& name : scenes) {
    auto sc = std::make_shared<const posh::scene::Scene>(
        posh::scene::loadScene((dir / (name + ".yaml")).string()));
    auto dyn = std::make_shared<posh::scene::DynamicScene>(sc);
    auto si = posh::ompl_bridge::makeSpaceInformation(dyn);
    ob::ScopedState<> start(si), goal(si);
    posh::ompl_bridge::fromPosition(sc->start, sc->dimension(), start.get());
    posh::ompl_bridge::fromPosition(sc->goal, sc->dimension(), goal.get());
    for (const auto& planner_name : planners) {
      for (const double limit : limits_ms) {
        std::vector<double> overshoot;
        for (int r = 0; r < runs; ++r) {
          auto pdef = std::make_shared<ob::ProblemDefinition>(si);
          pdef->setStartAndGoalStates(start, goal, posh::util::kGoalThreshold);
          ob::PlannerPtr planner = posh::planners::allocatePlanner(planner_name, si);
          planner->setProblemDefinition(pdef);
          overshoot.push_back(overshootMs(planner, limit));
        }
        if (per_scene) {
          std::printf("%-16s %-10s limit %4.1f ms: overshoot p50 %6.3f  p99 %6.3f  max %6.3f ms\n",
                      name.c_str(), planner_name.c_str(), limit, percentile(overshoot, 0.5),
                      percentile(overshoot, 0.99),
                      *std::max_element(overshoot.begin(), overshoot.end()));
        }
        auto& bucket = all[{planner_name, limit}];
        bucket.insert(bucket.end(), overshoot.begin(), overshoot.end());
      }
    }
  }
  const std::string title = "overshoot of solve() past the limit, " +
                            std::to_string(scenes.size()) + " scenes x " + std::to_string(runs) +
                            " runs per cell";
  printTable(title.c_str(), all);

  // The same with the app-side checkers: one query per run, the environment's own parameters.
  Buckets app;
  for (const auto kind :
       {posh::conventions::CheckerKind::Clearance, posh::conventions::CheckerKind::Grid}) {
    const posh::conventions::Environment env = posh::conventions::makeEnvironment(kind, runs);
    for (const auto& planner_name : planners) {
      for (const double limit : limits_ms) {
        auto& bucket = app[{planner_name, limit}];
        for (const auto& [s, g] : env.queries) {
          ob::ScopedState<> start(env.si), goal(env.si);
          start[0] = s.x();
          start[1] = s.y();
          goal[0] = g.x();
          goal[1] = g.y();
          auto pdef = std::make_shared<ob::ProblemDefinition>(env.si);
          pdef->setStartAndGoalStates(start, goal, posh::util::kGoalThreshold);
          ob::PlannerPtr planner = posh::planners::allocatePlanner(planner_name, env.si);
          for (const auto& [key, value] : env.params) planner->params().setParam(key, value);
          planner->setProblemDefinition(pdef);
          bucket.push_back(overshootMs(planner, limit));
        }
      }
    }
  }
  const std::string app_title =
      "the same with app checkers (clearance circles, isValid-only grid), " + std::to_string(runs) +
      " queries each";
  printTable(app_title.c_str(), app);
  return 0;
}
