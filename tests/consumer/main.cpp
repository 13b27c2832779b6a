// An app built against an installed POSH: builds a scene in code, selects POSH by name, solves
// and prints the status. Exit code 0 when an exact solution was found.

#include <iostream>
#include <memory>

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/util/Console.h>

#include "posh/ompl_bridge/OmplScene.h"
#include "posh/planners/PlannerRegistry.h"
#include "posh/scene/SceneLoader.h"

int main() {
  namespace ob = ompl::base;
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);

  // A 10 m x 10 m room with one round pillar between start and goal.
  posh::scene::Scene scene;
  scene.name = "consumer";
  scene.workspace.dimension = 2;
  scene.workspace.lower = {0.0, 0.0, 0.0};
  scene.workspace.upper = {10.0, 10.0, 0.0};
  scene.robot.radius = 0.3;
  scene.start = {1.0, 5.0, 0.0};
  scene.goal = {9.0, 5.0, 0.0};
  scene.horizon.duration = 5.0;
  scene.horizon.dt = 0.5;
  posh::scene::Obstacle pillar;
  pillar.name = "pillar";
  pillar.shape.kind = posh::scene::ShapeKind::Circle;
  pillar.shape.radius = 1.0;
  pillar.center = {5.0, 5.2, 0.0};
  scene.obstacles.push_back(pillar);
  posh::scene::validateScene(scene);  // throws SceneError naming the field if wrong

  auto dynamic_scene = std::make_shared<posh::scene::DynamicScene>(
      std::make_shared<const posh::scene::Scene>(scene));
  ob::SpaceInformationPtr si = posh::ompl_bridge::makeSpaceInformation(dynamic_scene);
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<> start(si), goal(si);
  posh::ompl_bridge::fromPosition(scene.start, 2, start.get());
  posh::ompl_bridge::fromPosition(scene.goal, 2, goal.get());
  pdef->setStartAndGoalStates(start, goal, 0.05);

  ob::PlannerPtr planner = posh::planners::allocatePlanner("POSH", si);
  posh::planners::applyParameters(*planner, {{"chains", "4"}});
  planner->setProblemDefinition(pdef);
  const ob::PlannerStatus status = planner->solve(5.0);
  std::cout << "planner " << planner->getName() << " status " << status.asString() << "\n";
  return status == ob::PlannerStatus::EXACT_SOLUTION ? 0 : 1;
}
