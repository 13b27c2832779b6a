#pragma once
/// @file
/// Planning once at t = 0 with a planner chosen by name: what `posh plan` and the Python
/// module's posh.plan do, and the JSON both report (`posh plan --json`).

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <ompl/base/Planner.h>
#include <ompl/geometric/PathGeometric.h>

#include "posh/scene/DynamicScene.h"
#include "posh/scene/Scene.h"

namespace posh::bench {

struct PlanRequest {
  std::string planner = "POSH";                   ///< planners::plannerNames()
  std::map<std::string, std::string> parameters;  ///< key=value, validated by the planner
  double time_limit = 5.0;                        ///< [s]
};

struct PlanOutcome {
  std::string scene;
  std::string planner;  ///< the planner's name
  std::string status;   ///< OMPL's words (PlannerStatus::asString())
  /// Graph planners: the graph objective of the best path; others: the path length [m];
  /// infinity without a path.
  double cost = 0.0;
  bool graph_planner = false;
  bool collision_free = false;    ///< a path whose smallest clearance is >= 0
  double clearance = -1.0;        ///< smallest clearance along the path [m]; -1 without a path
  int iterations = 0;             ///< LM iterations (graph planners)
  double time_ms = 0.0;           ///< wall time of solve()
  std::string lm_report;          ///< the graph planner's solver summary, "" otherwise
  std::vector<scene::Vec3> path;  ///< the solution's states (dimension() coordinates used)
  int dimension = 2;
  // For pictures (posh plan --svg): the planner, its scene and its solution.
  ompl::base::PlannerPtr planner_object;
  std::shared_ptr<scene::DynamicScene> dynamic_scene;
  std::shared_ptr<ompl::geometric::PathGeometric> solution;
};

/// Sets up the planner on `scene` from its start to its goal and solves once.
/// @throws std::invalid_argument for an unknown planner or a parameter it rejects (the
/// registry's messages).
PlanOutcome planOnce(std::shared_ptr<const scene::Scene> scene, const PlanRequest& request);

/// `posh plan --json`: scene, planner, status, cost, collision_free, iterations, time_ms, path.
std::string planJson(const PlanOutcome& outcome);

}  // namespace posh::bench
