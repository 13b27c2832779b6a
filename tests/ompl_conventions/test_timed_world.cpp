// An application's own moving world (ompl_bridge::TimedValidityChecker), not a POSH scene: the
// graph planners must avoid the application's obstacle where it will be when the robot gets
// there, and check their plans at those times. The truth here is analytic: a disc sweeping
// across the straight start-goal line.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/util/Console.h>

#include "posh/ompl_bridge/OmplScene.h"
#include "posh/ompl_bridge/TimedValidity.h"
#include "posh/planners/GraphPlanner.h"
#include "posh/planners/PlannerRegistry.h"
#include "posh/scene/SceneDistance.h"
#include "posh/scene/SceneLoader.h"

namespace ob = ompl::base;

namespace {

// A 20 x 10 box; a disc of radius 1.5 (robot's extent included) moves down through x = 10 at
// 1 m/s: centre (10, 9 - t). A robot going straight from (1, 5) to (19, 5) at 1.8 m/s meets it.
struct SweepingDisc {
  double clearance(double x, double y, double t) const {
    return std::hypot(x - 10.0, y - (9.0 - t)) - 1.5;
  }
};

class SweepingDiscChecker : public posh::ompl_bridge::TimedValidityChecker {
 public:
  SweepingDiscChecker(const ob::SpaceInformationPtr& si, bool with_clearance)
      : TimedValidityChecker(si) {
    if (with_clearance) specs_.clearanceComputationType = ob::StateValidityCheckerSpecs::EXACT;
  }
  double now() const override { return now_; }
  bool isValidAt(const ob::State* s, double t) const override {
    return si_->satisfiesBounds(s) && at(s, t) > 0.0;
  }
  double clearanceAt(const ob::State* s, double t) const override { return at(s, t); }
  double now_ = 0.0;

 private:
  double at(const ob::State* s, double t) const {
    const auto* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
    return disc_.clearance(v[0], v[1], t);
  }
  SweepingDisc disc_;
};

struct World {
  ob::SpaceInformationPtr si;
  std::shared_ptr<SweepingDiscChecker> checker;
  ob::ProblemDefinitionPtr pdef;
};

World makeWorld(bool with_clearance) {
  auto space = std::make_shared<ob::RealVectorStateSpace>(2);
  ob::RealVectorBounds b(2);
  b.setLow(0, 0.0);
  b.setLow(1, 0.0);
  b.setHigh(0, 20.0);
  b.setHigh(1, 10.0);
  space->setBounds(b);
  World w;
  w.si = std::make_shared<ob::SpaceInformation>(space);
  w.checker = std::make_shared<SweepingDiscChecker>(w.si, with_clearance);
  w.si->setStateValidityChecker(w.checker);
  w.si->setup();
  w.pdef = std::make_shared<ob::ProblemDefinition>(w.si);
  ob::ScopedState<> start(w.si), goal(w.si);
  start[0] = 1.0;
  start[1] = 5.0;
  goal[0] = 19.0;
  goal[1] = 5.0;
  w.pdef->setStartAndGoalStates(start, goal, 0.05);
  return w;
}

// The smallest analytic clearance of the planned states at their planned times [m].
double plannedClearance(const posh::planners::GraphPlanner& planner, double now) {
  SweepingDisc disc;
  double c = 1e300;
  const auto& states = planner.lastPathStates();
  const auto& times = planner.lastPathTimes();
  for (std::size_t i = 0; i < states.size(); ++i) {
    c = std::min(c, disc.clearance(states[i][0], states[i][1], now + times[i]));
  }
  return c;
}

std::shared_ptr<posh::planners::GraphPlanner> planIn(World& w, const std::string& name,
                                                     const std::string& prediction) {
  auto planner = std::dynamic_pointer_cast<posh::planners::GraphPlanner>(
      posh::planners::allocatePlanner(name, w.si));
  // 10 s from start to goal: the straight line reaches x = 10 at t = 5 s, when the disc is at
  // y = 4, across the line.
  posh::planners::applyParameters(
      *planner, {{"prediction", prediction}, {"total_time", "10"}, {"support_states", "40"}});
  planner->setProblemDefinition(w.pdef);
  planner->setup();
  return planner;
}

class TimedWorld : public ::testing::TestWithParam<bool> {};  // with clearance, or isValid only

TEST_P(TimedWorld, PlansAvoidTheAppsObstacleWhereItWillBe) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  for (const std::string name : {"POSH", "GPMP2", "GPMPGraph"}) {
    SCOPED_TRACE(name);
    World w = makeWorld(GetParam());
    auto planner = planIn(w, name, "constant_velocity");
    const auto status = planner->solve(5.0);
    ASSERT_TRUE(status == ob::PlannerStatus::EXACT_SOLUTION) << status.asString();
    EXPECT_TRUE(planner->lastCheck().at_plan_times);
    EXPECT_TRUE(planner->lastCheck().passed);
    // A sampled field knows the disc's edge to about a cell.
    EXPECT_GE(plannedClearance(*planner, 0.0), GetParam() ? 0.0 : -0.1);
  }
}

TEST_P(TimedWorld, AFrozenPlanWouldMeetIt) {
  // The same problem planned against the world as it is now: the disc is above the line, so
  // the plan goes straight and is where the disc will be. This is what the test above guards.
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  World w = makeWorld(GetParam());
  auto planner = planIn(w, "GPMP2", "none");
  planner->solve(5.0);
  EXPECT_FALSE(planner->lastCheck().at_plan_times);  // a frozen plan is checked at now
  EXPECT_LT(plannedClearance(*planner, 0.0), -0.5);
}

TEST_P(TimedWorld, OnlineStepsReadTheWorldAsTimeAdvances) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  World w = makeWorld(GetParam());
  auto planner = planIn(w, "POSH", "constant_velocity");
  ASSERT_EQ(planner->solve(5.0), ob::PlannerStatus::EXACT_SOLUTION);
  const double dt = 0.25;  // 10 s / 40 support states
  for (int step = 1; step <= 12; ++step) {
    SCOPED_TRACE(step);
    const Eigen::VectorXd next = planner->plannedStateAt(dt);
    w.checker->now_ += dt;
    planner->commitStep(next.head(2));
    ob::ScopedState<> start(w.si);
    start[0] = next[0];
    start[1] = next[1];
    w.pdef->clearStartStates();
    w.pdef->addStartState(start);
    w.pdef->clearSolutionPaths();
    planner->solve(1.0);
    ASSERT_FALSE(planner->lastPathStates().empty());
    // The root moves with the robot and the plan is timed from the app's new now.
    EXPECT_NEAR(planner->trajectoryGraph()->time(), w.checker->now_, 1e-12);
    EXPECT_GE(plannedClearance(*planner, w.checker->now_), GetParam() ? -1e-3 : -0.1);
  }
}

INSTANTIATE_TEST_SUITE_P(Checkers, TimedWorld, ::testing::Bool(),
                         [](const ::testing::TestParamInfo<bool>& info) {
                           return std::string(info.param ? "Clearance" : "IsValidOnly");
                         });

// The timed motion check against brute force on a POSH scene with moving obstacles: a segment
// the validator accepts at its times keeps the robot clear at every millisecond of its
// traversal; one it rejects is in collision somewhere along it.
TEST(TimedMotionCheck, AgreesWithDenseSamplingAtTheSegmentsTimes) {
  auto sc = std::make_shared<const posh::scene::Scene>(
      posh::scene::loadScene(std::string(POSH_SOURCE_DIR) + "/scenes/narrow_passage.yaml"));
  auto dyn = std::make_shared<posh::scene::DynamicScene>(sc);
  auto si = posh::ompl_bridge::makeSpaceInformation(dyn);
  const auto* mv =
      dynamic_cast<const posh::ompl_bridge::SceneMotionValidator*>(si->getMotionValidator().get());
  ASSERT_NE(mv, nullptr);
  posh::scene::SceneDistanceOptions brute;
  brute.use_broadphase = false;
  const posh::scene::SceneDistance truth(*dyn, brute);
  std::mt19937 rng(3);
  const auto& ws = sc->workspace;
  std::uniform_real_distribution<double> ux(ws.lower.x(), ws.upper.x());
  std::uniform_real_distribution<double> uy(ws.lower.y(), ws.upper.y());
  std::uniform_real_distribution<double> ut(0.0, sc->horizon.duration);
  std::uniform_real_distribution<double> ud(0.2, 3.0);
  int accepted = 0, rejected = 0;
  for (int k = 0; k < 300; ++k) {
    const posh::scene::Vec3 a(ux(rng), uy(rng), 0), b(ux(rng), uy(rng), 0);
    const double ta = ut(rng), tb = ta + ud(rng);
    const bool ok = mv->validFractionAt(a, ta, b, tb) >= 1.0;
    const std::vector<posh::scene::Vec3> points{a, b};
    EXPECT_EQ(mv->validSegmentsAt(points, {ta, tb}) == 1, ok);
    double worst = 1e300;
    const int samples = static_cast<int>(std::ceil((tb - ta) * 1000.0));
    for (int i = 0; i <= samples; ++i) {
      const double s = static_cast<double>(i) / samples;
      worst = std::min(worst,
                       truth.minDistance(a + s * (b - a), ta + s * (tb - ta)) - sc->robot.radius);
    }
    if (ok) {
      ++accepted;
      EXPECT_GE(worst, -1e-3) << k;  // the validator's tolerance
    } else {
      ++rejected;
    }
  }
  // Both outcomes occur, so the comparison means something.
  EXPECT_GT(accepted, 20);
  EXPECT_GT(rejected, 20);
}

}  // namespace
