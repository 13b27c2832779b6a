// Online replanning with POSH through the plain OMPL interface, among moving obstacles.
//
//   demo_online_replanning [SCENE.yaml]   (default: the committed scenes/narrow_passage.yaml)
//
// The control loop an app writes (docs/design.md §5, Algorithm 1 of the paper):
//   solve at t = 0
//   repeat every control period dt:
//     execute the first step of the plan      (here: jump to the planned state at t + dt)
//     advance the DynamicScene by dt          (the obstacles move; the checker sees them)
//     make the reached state the new start on the ProblemDefinition
//     solve again
// Because the new start is the next node of POSH's last best path, POSH commits the step: it
// re-roots its graph there, prunes what can no longer be reached, and re-optimises the rest
// warm-started against the moved obstacles. Nothing is rebuilt, so a step takes milliseconds.
// (To replan from scratch instead, call planner->clear() before solve().)
//
// This demo executes the plan exactly (no execution or localisation noise); the benchmark
// harness (posh::online::runEpisode) adds the scene's noise and checks the executed motion.
// Exit code: 0 when the robot reached the goal without touching an obstacle, 1 otherwise.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/util/Console.h>

#include "posh/ompl_bridge/OmplScene.h"
#include "posh/planners/GraphPlanner.h"
#include "posh/planners/PlannerRegistry.h"
#include "posh/scene/SceneLoader.h"
#include "posh/util/Limits.h"

// The committed scenes; CMakeLists.txt defines this for the demos. A copy built elsewhere falls
// back to ./scenes, or uses ${POSH_SCENES_DIR} from find_package(posh) (the installed scenes).
#ifndef POSH_SCENES_DIR
#define POSH_SCENES_DIR "scenes"
#endif

namespace ob = ompl::base;

namespace {

// The position the plan reaches `dt` seconds after its start (the next support state).
posh::scene::Vec3 plannedPositionAfter(const posh::planners::GraphPlanner& planner, double dt) {
  const Eigen::VectorXd x = planner.plannedStateAt(dt);  // [p; v]
  posh::scene::Vec3 p = posh::scene::Vec3::Zero();
  p.head(x.size() / 2) = x.head(x.size() / 2);
  return p;
}

// Smallest clearance [m] along the part of the plan executed during the next dt: the dense
// (GP-interpolated) path states in [0, dt], each against the obstacles at its own time.
double executedClearance(const posh::planners::GraphPlanner& planner,
                         const posh::ompl_bridge::SceneValidityChecker& checker, double now,
                         double dt) {
  const auto& states = planner.lastPathStates();
  const auto& times = planner.lastPathTimes();
  double worst = 1e300;
  for (std::size_t k = 0; k < states.size() && times[k] <= dt + 1e-9; ++k) {
    posh::scene::Vec3 p = posh::scene::Vec3::Zero();
    p.head(states[k].size() / 2) = states[k].head(states[k].size() / 2);
    worst = std::min(worst, checker.clearanceAt(p, now + times[k]));
  }
  return worst;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string scene_file =
      argc > 1 ? argv[1] : std::string(POSH_SCENES_DIR) + "/narrow_passage.yaml";
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);

  std::shared_ptr<const posh::scene::Scene> scene;
  try {
    scene = std::make_shared<const posh::scene::Scene>(posh::scene::loadScene(scene_file));
  } catch (const posh::scene::SceneError& e) {
    std::cerr << "error " << e.what() << "\n";
    return 2;
  }
  std::cout << posh::scene::describe(*scene) << "\n";
  const int d = scene->dimension();
  const double dt = scene->horizon.dt;

  // The scene in motion, shared by the validity checker: advancing it moves the obstacles that
  // every later solve() plans against.
  auto dynamic_scene = std::make_shared<posh::scene::DynamicScene>(scene);
  ob::SpaceInformationPtr si = posh::ompl_bridge::makeSpaceInformation(dynamic_scene);
  const auto& checker =
      dynamic_cast<const posh::ompl_bridge::SceneValidityChecker&>(*si->getStateValidityChecker());

  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<> start(si), goal(si);
  posh::ompl_bridge::fromPosition(scene->start, d, start.get());
  posh::ompl_bridge::fromPosition(scene->goal, d, goal.get());
  pdef->setStartAndGoalStates(start, goal, posh::util::kGoalThreshold);

  ob::PlannerPtr planner = posh::planners::allocatePlanner("POSH", si);
  posh::planners::applyParameters(*planner, {{"chains", "4"}, {"interconnect_ratio", "0.5"}});
  planner->setProblemDefinition(pdef);
  planner->setup();
  // The POSH-specific view (best path states and times) of the same planner object.
  auto& graph_planner = dynamic_cast<posh::planners::GraphPlanner&>(*planner);
  graph_planner.setOnline(true);  // stepped from the first solve: a window from t = 0

  auto timedSolve = [&](double& ms) {
    const auto t0 = std::chrono::steady_clock::now();
    const ob::PlannerStatus status = planner->solve(2.0);  // time limit per step [s]
    ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return status;
  };

  // One line per control step: the time, where the robot is, the planner's answer there and
  // its wall time, and the smallest clearance along the motion executed next (over [t, t + dt]).
  std::printf("%6s  %16s  %-20s  %9s  %8s\n", "t [s]", "position [m]", "status", "clear [m]", "ms");
  posh::scene::Vec3 position = scene->start;
  bool collided = false;
  const int layers = scene->horizon.layers();  // the plan shrinks by one layer per step
  for (int step = 0; step < layers; ++step) {
    if (step > 0) {
      // Step the planner's graph to where the robot is now, and make that the new start of the
      // same ProblemDefinition (a start that differs from the graph's root would rebuild).
      graph_planner.commitStep(position.head(d));
      ob::ScopedState<> measured(si);
      posh::ompl_bridge::fromPosition(position, d, measured.get());
      pdef->clearStartStates();
      pdef->addStartState(measured);
      pdef->clearSolutionPaths();
    }
    double ms = 0.0;
    const ob::PlannerStatus status = timedSolve(ms);  // step 0 builds, later steps replan
    if (graph_planner.lastPathStates().empty()) {
      std::printf("%6.2f  no plan (%s)\n", dynamic_scene->time(), status.asString().c_str());
      return 1;
    }
    const double clearance = executedClearance(graph_planner, checker, dynamic_scene->time(), dt);
    collided = collided || clearance < 0.0;
    std::printf("%6.2f  (%6.2f, %6.2f)  %-20s  %9.3f  %8.2f\n", dynamic_scene->time(), position.x(),
                position.y(), status.asString().c_str(), clearance, ms);

    // Execute one period of the plan; the world moves on meanwhile.
    position = plannedPositionAfter(graph_planner, dt);
    dynamic_scene->advance(dt);
  }
  std::printf("%6.2f  (%6.2f, %6.2f)  %-20s\n", dynamic_scene->time(), position.x(), position.y(),
              "horizon reached");

  const double to_goal = (position - scene->goal).norm();
  const bool reached = to_goal <= scene->robot.radius;
  std::cout << "distance to goal " << to_goal << " m; " << (collided ? "collided" : "no collision")
            << "; " << (reached && !collided ? "success" : "failure") << "\n";
  return reached && !collided ? 0 : 1;
}
