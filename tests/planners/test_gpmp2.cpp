// GPMP2 through the OMPL interface on real scenes: collision-free paths, statuses for bad
// input, and agreement of the linear back-ends.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include <ompl/util/Console.h>

#include "PlannerTestUtil.h"
#include "posh/planners/GPMP2.h"
#include "posh/planners/PlannerRegistry.h"
#include "posh/solver/LinearSolver.h"

namespace ob = ompl::base;
namespace og = ompl::geometric;
using posh::planners::GPMP2;
using posh::scene::DynamicScene;
using posh::scene::Scene;
using posh::scene::Vec3;
using posh::testing::loadCommittedScene;
using posh::testing::makeProblem;
using posh::testing::minClearance;

namespace {

struct PlanRun {
  ob::PlannerStatus status;
  std::shared_ptr<og::PathGeometric> path;
  std::shared_ptr<GPMP2> planner;
};

PlanRun runGpmp2(const std::shared_ptr<const Scene>& s,
                 const std::map<std::string, std::string>& params = {}) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  auto dyn = std::make_shared<DynamicScene>(s);
  auto si = posh::ompl_bridge::makeSpaceInformation(dyn);
  auto planner = std::make_shared<GPMP2>(si);
  posh::planners::applyParameters(*planner, params);
  auto pdef = makeProblem(si, *s);
  planner->setProblemDefinition(pdef);
  planner->setup();
  PlanRun r{planner->solve(5.0), nullptr, planner};
  if (pdef->hasSolution()) {
    r.path = std::dynamic_pointer_cast<og::PathGeometric>(pdef->getSolutionPath());
  }
  return r;
}

// A disc blocking the straight line from start to goal (slightly off-axis so the side is clear).
std::shared_ptr<const Scene> blockedLineScene() {
  Scene s = posh::testing::emptySquareScene("blocked_line", Vec3(2, 10, 0), Vec3(18, 10, 0), 10);
  s.robot.radius = 0.5;
  posh::scene::Obstacle o;
  o.name = "blocker";
  o.shape.kind = posh::scene::ShapeKind::Circle;
  o.shape.radius = 2.0;
  o.center = Vec3(10, 9.8, 0);
  s.obstacles.push_back(o);
  posh::scene::validateScene(s);
  return std::make_shared<const Scene>(s);
}

}  // namespace

TEST(GPMP2, FindsACollisionFreePathOnMultiObstacle) {
  const auto s = loadCommittedScene("multi_obstacle");
  const PlanRun r = runGpmp2(s);
  ASSERT_EQ(r.status, ob::PlannerStatus::EXACT_SOLUTION);
  ASSERT_TRUE(r.path);
  DynamicScene dyn(s);
  EXPECT_GE(minClearance(*r.path, dyn), 0.0);
  EXPECT_NEAR(r.path->getState(0)->as<ob::RealVectorStateSpace::StateType>()->values[0], 0.0, 1e-3);
  EXPECT_TRUE(r.planner->lastSummary().converged());
}

TEST(GPMP2, GoesAroundAnObstacleOnTheStraightLine) {
  const auto s = blockedLineScene();
  const PlanRun r = runGpmp2(s);
  ASSERT_EQ(r.status, ob::PlannerStatus::EXACT_SOLUTION);
  DynamicScene dyn(s);
  EXPECT_GE(minClearance(*r.path, dyn), 0.0);
  // It went around: the path leaves the start-goal line by more than the disc's radius.
  double max_offset = 0;
  for (std::size_t i = 0; i < r.path->getStateCount(); ++i) {
    const double y = r.path->getState(i)->as<ob::RealVectorStateSpace::StateType>()->values[1];
    max_offset = std::max(max_offset, std::abs(y - 10.0));
  }
  EXPECT_GT(max_offset, 2.0);
}

TEST(GPMP2, LinearBackEndsAgree) {
  const auto s = loadCommittedScene("multi_obstacle");
  std::vector<std::shared_ptr<og::PathGeometric>> paths;
  // Every back-end, the default block_cholesky first (the reference).
  for (const std::string& solver : posh::solver::linearSolverNames()) {
    const PlanRun r = runGpmp2(s, {{"linear_solver", solver}});
    ASSERT_EQ(r.status, ob::PlannerStatus::EXACT_SOLUTION) << solver;
    paths.push_back(r.path);
  }
  ASSERT_EQ(posh::solver::linearSolverNames().front(), posh::solver::defaultLinearSolverName());
  ASSERT_EQ(paths.size(), 4u);
  for (std::size_t k = 1; k < paths.size(); ++k) {
    ASSERT_EQ(paths[k]->getStateCount(), paths[0]->getStateCount());
    for (std::size_t i = 0; i < paths[0]->getStateCount(); ++i) {
      const auto* a = paths[0]->getState(i)->as<ob::RealVectorStateSpace::StateType>();
      const auto* b = paths[k]->getState(i)->as<ob::RealVectorStateSpace::StateType>();
      EXPECT_NEAR(a->values[0], b->values[0], 1e-5);
      EXPECT_NEAR(a->values[1], b->values[1], 1e-5);
    }
  }
}

// The LM records the cost it compared when it accepted a step, so a non-increasing history alone
// holds by construction. What can fail: one entry per accepted step, each strictly lower, the
// history's ends being the summary's initial and final costs, and the final one being the cost
// of the trajectory the planner kept, evaluated afresh factor by factor (Problem::cost, not the
// normal equations' linearisation the LM used).
TEST(GPMP2, AcceptedStepsLowerTheCostOfTheKeptTrajectory) {
  const PlanRun r = runGpmp2(loadCommittedScene("multi_obstacle"));
  ASSERT_EQ(r.status, ob::PlannerStatus::EXACT_SOLUTION);
  const auto& summary = r.planner->lastSummary();
  const auto& history = summary.cost_history;
  ASSERT_GE(summary.accepted_steps, 1);
  ASSERT_EQ(history.size(), static_cast<std::size_t>(summary.accepted_steps) + 1);
  EXPECT_EQ(history.front(), summary.initial_cost);
  EXPECT_EQ(history.back(), summary.final_cost);
  for (std::size_t i = 1; i < history.size(); ++i) EXPECT_LT(history[i], history[i - 1]) << i;
  const double recomputed = r.planner->trajectoryGraph()->totalCost();
  EXPECT_NEAR(summary.final_cost, recomputed, 1e-9 * std::max(1.0, recomputed));
  std::printf("[ cost     ] initial %.6g, final %.6g, recomputed %.6g, %d accepted steps\n",
              summary.initial_cost, summary.final_cost, recomputed, summary.accepted_steps);
}

TEST(GPMP2, ReportsInvalidStartAndGoal) {
  Scene s = *blockedLineScene();
  s.start = Vec3(10, 9.8, 0);  // inside the disc
  validateScene(s);
  EXPECT_EQ(runGpmp2(std::make_shared<const Scene>(s)).status, ob::PlannerStatus::INVALID_START);
  s = *blockedLineScene();
  s.goal = Vec3(10, 9.8, 0);
  EXPECT_EQ(runGpmp2(std::make_shared<const Scene>(s)).status, ob::PlannerStatus::INVALID_GOAL);
  // A moving obstacle over the goal now may be gone by the arrival: the planner plans towards
  // it instead of refusing. A static one there still makes the goal invalid.
  s = *blockedLineScene();
  posh::scene::Obstacle walker = s.obstacles.front();
  walker.name = "walker";
  walker.shape.radius = 0.5;
  walker.center = s.goal;
  walker.motion.kind = posh::scene::MotionKind::Bounce;
  walker.motion.velocity = Vec3(0, 1, 0);
  walker.motion.lower = Vec3(0, 0, 0);
  walker.motion.upper = Vec3(20, 20, 0);
  s.obstacles.push_back(walker);
  validateScene(s);
  const auto status = runGpmp2(std::make_shared<const Scene>(s)).status;
  EXPECT_NE(status, ob::PlannerStatus::INVALID_GOAL);
  EXPECT_TRUE(status == ob::PlannerStatus::EXACT_SOLUTION ||
              status == ob::PlannerStatus::APPROXIMATE_SOLUTION)
      << status.asString();
}

TEST(GPMP2, RejectsUnknownAndOutOfRangeParameters) {
  auto dyn = std::make_shared<DynamicScene>(loadCommittedScene("multi_obstacle"));
  auto si = posh::ompl_bridge::makeSpaceInformation(dyn);
  GPMP2 planner(si);
  EXPECT_THROW(posh::planners::applyParameters(planner, {{"no_such_thing", "1"}}),
               std::invalid_argument);
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  EXPECT_THROW(posh::planners::applyParameters(planner, {{"check_inter", "-3"}}),
               std::invalid_argument);
  EXPECT_THROW(posh::planners::applyParameters(planner, {{"linear_solver", "magic"}}),
               std::invalid_argument);
  EXPECT_NO_THROW(posh::planners::applyParameters(planner, {{"check_inter", "3"}}));
  EXPECT_EQ(planner.settings().graph.check_inter, 3);
  EXPECT_FALSE(planner.params().hasParam("chains"));  // GPMP2 has exactly one chain
}
