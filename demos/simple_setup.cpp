// POSH through ompl::geometric::SimpleSetup: the smallest complete use of the library.
//
//   demo_simple_setup [SCENE.yaml]      (default: the committed scenes/multi_obstacle.yaml)
//
// Steps: load a scene file, wrap it in a DynamicScene (its time starts at 0), get an OMPL
// SpaceInformation over it (state space = the workspace, validity = exact FCL clearance), choose
// POSH by name, set its parameters from strings, solve, print the path.
// Exit code: 0 when a path was found, 1 when not, 2 on invalid input.

#include <iostream>
#include <map>
#include <memory>
#include <string>

#include <ompl/base/ScopedState.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/util/Console.h>

#include "posh/ompl_bridge/OmplScene.h"
#include "posh/planners/PlannerRegistry.h"
#include "posh/scene/SceneLoader.h"
#include "posh/util/Limits.h"

// The committed scenes; CMakeLists.txt defines this for the demos. A copy built elsewhere falls
// back to ./scenes, or uses ${POSH_SCENES_DIR} from find_package(posh) (the installed scenes).
#ifndef POSH_SCENES_DIR
#define POSH_SCENES_DIR "scenes"
#endif

namespace ob = ompl::base;
namespace og = ompl::geometric;

int main(int argc, char** argv) {
  const std::string scene_file =
      argc > 1 ? argv[1] : std::string(POSH_SCENES_DIR) + "/multi_obstacle.yaml";
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);  // OMPL's own info messages off

  // 1. The scene. loadScene() validates the file; errors name the file, line and field.
  std::shared_ptr<const posh::scene::Scene> scene;
  try {
    scene = std::make_shared<const posh::scene::Scene>(posh::scene::loadScene(scene_file));
  } catch (const posh::scene::SceneError& e) {
    std::cerr << "error " << e.what() << "\n";
    return 2;
  }
  std::cout << posh::scene::describe(*scene) << "\n";

  // 2. OMPL's view of the scene. The DynamicScene is shared with the validity checker, so
  //    advancing it (see online_replanning.cpp) moves the obstacles the planner sees.
  auto dynamic_scene = std::make_shared<posh::scene::DynamicScene>(scene);
  ob::SpaceInformationPtr si = posh::ompl_bridge::makeSpaceInformation(dynamic_scene);

  og::SimpleSetup setup(si);
  ob::ScopedState<> start(si), goal(si);
  posh::ompl_bridge::fromPosition(scene->start, scene->dimension(), start.get());
  posh::ompl_bridge::fromPosition(scene->goal, scene->dimension(), goal.get());
  setup.setStartAndGoalStates(start, goal, posh::util::kGoalThreshold);

  // 3. The planner, chosen by name (any of posh::planners::plannerNames() works here, including
  //    OMPL's own planners). Parameters are OMPL ParamSet entries, so they can come straight
  //    from a config file or the command line as strings.
  ob::PlannerPtr planner = posh::planners::allocatePlanner("POSH", si);
  const std::map<std::string, std::string> parameters = {
      {"chains", "6"},                // N_I: trajectory chains between start and goal
      {"interconnect_ratio", "0.5"},  // R_I: cross edges at half of the layers
      // A one-shot plan in OMPL's geometric sense: the world frozen at t = 0, as the validity
      // checker sees it (the default, constant_velocity, plans against where the obstacles
      // will be, which an online loop wants and a frozen check rejects).
      {"prediction", "none"},
  };
  if (!planner->params().setParams(parameters, /*ignoreUnknown=*/false)) {
    std::cerr << "rejected parameter; POSH accepts: "
              << posh::planners::describeParameters(*planner) << "\n";
    return 2;
  }
  setup.setPlanner(planner);

  // 4. Solve. POSH takes its number of support states and total time from the scene's horizon.
  const ob::PlannerStatus status = setup.solve(5.0);
  std::cout << "planner: " << planner->getName() << " ("
            << posh::planners::describeParameters(*planner) << ")\n"
            << "status:  " << status.asString() << "\n";
  if (!setup.haveSolutionPath()) return 1;

  // 5. The path: a PathGeometric of workspace positions (x y per row for a 2D scene).
  og::PathGeometric& path = setup.getSolutionPath();
  std::cout << "path:    " << path.getStateCount() << " states, length " << path.length()
            << " m, planning time " << setup.getLastPlanComputationTime() << " s\n";
  path.printAsMatrix(std::cout);
  return status == ob::PlannerStatus::EXACT_SOLUTION ? 0 : 1;
}
