#pragma once
// Shared set-up for planner tests: scenes, problem definitions and independent path checks.

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/geometric/PathGeometric.h>

#include "posh/ompl_bridge/OmplScene.h"
#include "posh/scene/SceneLoader.h"

namespace posh::testing {

inline std::shared_ptr<const scene::Scene> loadCommittedScene(const std::string& name) {
  return std::make_shared<const scene::Scene>(
      scene::loadScene(std::string(POSH_SOURCE_DIR) + "/scenes/" + name + ".yaml"));
}

/// An empty 2D world of 20 m x 20 m from `start` to `goal` over `duration` seconds in steps of
/// 0.5 s, with the scene's default robot; tests add their obstacles and robot.
inline scene::Scene emptySquareScene(const std::string& name, const scene::Vec3& start,
                                     const scene::Vec3& goal, double duration) {
  scene::Scene s;
  s.name = name;
  s.workspace.dimension = 2;
  s.workspace.lower = scene::Vec3(0, 0, 0);
  s.workspace.upper = scene::Vec3(20, 20, 0);
  s.start = start;
  s.goal = goal;
  s.horizon.duration = duration;
  s.horizon.dt = 0.5;
  return s;
}

/// A problem definition with the scene's start and goal.
inline ompl::base::ProblemDefinitionPtr makeProblem(const ompl::base::SpaceInformationPtr& si,
                                                    const scene::Scene& s) {
  auto pdef = std::make_shared<ompl::base::ProblemDefinition>(si);
  ompl::base::ScopedState<> start(si), goal(si);
  ompl_bridge::fromPosition(s.start, s.dimension(), start.get());
  ompl_bridge::fromPosition(s.goal, s.dimension(), goal.get());
  pdef->setStartAndGoalStates(start, goal, 0.05);
  return pdef;
}

/// Smallest clearance [m] (signed distance minus robot radius) along a path, every segment
/// sampled each centimetre, at the scene's current time. Independent of the planner's checks.
inline double minClearance(const ompl::geometric::PathGeometric& path,
                           const scene::DynamicScene& dyn) {
  scene::SceneDistance distance(dyn);
  const int d = dyn.scene().dimension();
  double worst = 1e300;
  for (std::size_t i = 0; i + 1 < path.getStateCount(); ++i) {
    const scene::Vec3 a = ompl_bridge::toPosition(path.getState(i), d);
    const scene::Vec3 b = ompl_bridge::toPosition(path.getState(i + 1), d);
    const int samples = std::max(1, static_cast<int>((b - a).norm() / 0.01));
    for (int k = 0; k <= samples; ++k) {
      const scene::Vec3 p = a + (b - a) * (static_cast<double>(k) / samples);
      worst = std::min(worst, distance.minDistance(p, dyn.time()) - dyn.scene().robot.radius);
      if (!dyn.scene().workspace.contains(p)) worst = std::min(worst, -1.0);
    }
  }
  return worst;
}

}  // namespace posh::testing
