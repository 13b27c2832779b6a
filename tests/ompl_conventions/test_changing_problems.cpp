// An OMPL application changes its problem between solves, as a navigation app does when a new
// target is clicked: every graph planner must then plan the new problem, not return the old plan
// with its last state replaced. Checked with app-side checkers (not POSH's scene checker), in 2D
// and 3D, through SimpleSetup as an app uses it.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <ompl/base/ScopedState.h>
#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/util/Console.h>

#include "Environments.h"
#include "posh/planners/GraphPlanner.h"
#include "posh/planners/PlannerRegistry.h"

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

// Spheres (3D) with analytic clearance, the 3D counterpart of the circles' checker.
struct Sphere {
  double x, y, z, r;
};

class SphereChecker : public ob::StateValidityChecker {
 public:
  SphereChecker(const ob::SpaceInformationPtr& si, std::vector<Sphere> spheres)
      : ob::StateValidityChecker(si), spheres_(std::move(spheres)) {
    specs_.clearanceComputationType = ob::StateValidityCheckerSpecs::EXACT;
  }
  bool isValid(const ob::State* s) const override {
    return si_->satisfiesBounds(s) && clearance(s) > 0.0;
  }
  double clearance(const ob::State* s) const override {
    const auto* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
    double c = 1e300;
    for (const auto& o : spheres_) {
      c = std::min(c, std::sqrt((v[0] - o.x) * (v[0] - o.x) + (v[1] - o.y) * (v[1] - o.y) +
                                (v[2] - o.z) * (v[2] - o.z)) -
                          o.r);
    }
    return c;
  }

 private:
  std::vector<Sphere> spheres_;
};

std::shared_ptr<og::SimpleSetup> setup2d() {
  auto si = posh::conventions::boxSpace(0.0, 0.0, 15.7, 11.3);
  si->setStateValidityChecker(
      std::make_shared<posh::conventions::CircleChecker>(si, posh::conventions::circleField()));
  return std::make_shared<og::SimpleSetup>(si);
}

std::shared_ptr<og::SimpleSetup> setup3d() {
  auto space = std::make_shared<ob::RealVectorStateSpace>(3);
  space->setBounds(0.0, 10.0);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker(std::make_shared<SphereChecker>(
      si, std::vector<Sphere>{{5.0, 5.0, 5.0, 1.5}, {3.0, 7.0, 4.0, 1.0}, {7.0, 3.0, 6.0, 1.0}}));
  return std::make_shared<og::SimpleSetup>(si);
}

ob::ScopedState<> at(const og::SimpleSetup& ss, const std::vector<double>& p) {
  ob::ScopedState<> s(ss.getSpaceInformation());
  for (std::size_t k = 0; k < p.size(); ++k) s[k] = p[k];
  return s;
}

double distance(const og::SimpleSetup& ss, const ob::State* a, const ob::State* b) {
  return ss.getSpaceInformation()->distance(a, b);
}

// The longest segment of the path: a plan to the old goal with the new goal glued on has one
// segment as long as the distance between the goals.
double longestSegment(const og::SimpleSetup& ss, const og::PathGeometric& path) {
  double longest = 0.0;
  for (std::size_t i = 0; i + 1 < path.getStateCount(); ++i) {
    longest = std::max(longest, distance(ss, path.getState(i), path.getState(i + 1)));
  }
  return longest;
}

struct Case {
  std::string planner;
  int dimension;
};

class ChangingProblems : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
    ss_ = GetParam().dimension == 2 ? setup2d() : setup3d();
    ss_->setPlanner(
        posh::planners::allocatePlanner(GetParam().planner, ss_->getSpaceInformation()));
    // Plans against the checker as it is (no prediction): the app's world does not move here.
    ss_->getPlanner()->params().setParam("prediction", "none");
  }
  std::vector<double> start() const {
    return GetParam().dimension == 2 ? std::vector<double>{1.0, 1.0}
                                     : std::vector<double>{1.0, 1.0, 1.0};
  }
  std::vector<double> goalA() const {
    return GetParam().dimension == 2 ? std::vector<double>{14.5, 10.0}
                                     : std::vector<double>{9.0, 9.0, 9.0};
  }
  std::vector<double> goalB() const {
    return GetParam().dimension == 2 ? std::vector<double>{14.5, 1.0}
                                     : std::vector<double>{9.0, 1.0, 9.0};
  }
  // Solves and checks the answer is an exact path from `from` to `to` without a long jump.
  void solveAndExpect(const std::vector<double>& from, const std::vector<double>& to) {
    ss_->getProblemDefinition()->clearSolutionPaths();
    ASSERT_EQ(ss_->solve(5.0), ob::PlannerStatus::EXACT_SOLUTION);
    og::PathGeometric& path = ss_->getSolutionPath();
    ASSERT_GE(path.getStateCount(), 2u);
    EXPECT_LT(distance(*ss_, path.getState(0), at(*ss_, from).get()), 1e-9);
    EXPECT_LT(distance(*ss_, path.getState(path.getStateCount() - 1), at(*ss_, to).get()), 1e-9);
    // Dense paths from the graph: segments of a fraction of a metre, never the goal-to-goal jump.
    EXPECT_LT(longestSegment(*ss_, path), 1.5);
    EXPECT_TRUE(path.check());
  }
  std::shared_ptr<og::SimpleSetup> ss_;
};

TEST_P(ChangingProblems, ANewGoalIsPlannedWithoutClear) {
  ss_->setStartAndGoalStates(at(*ss_, start()), at(*ss_, goalA()));
  solveAndExpect(start(), goalA());
  ss_->setGoalState(at(*ss_, goalB()));
  solveAndExpect(start(), goalB());
  ss_->setGoalState(at(*ss_, goalA()));  // and back
  solveAndExpect(start(), goalA());
}

TEST_P(ChangingProblems, ANewStartIsPlannedWithoutClear) {
  ss_->setStartAndGoalStates(at(*ss_, start()), at(*ss_, goalA()));
  solveAndExpect(start(), goalA());
  // A new query far from the old start (not a step of an episode: no commitStep()).
  const std::vector<double> other = goalB();
  ss_->setStartState(at(*ss_, other));
  solveAndExpect(other, goalA());
}

TEST_P(ChangingProblems, ANewProblemDefinitionIsPlannedWithoutClear) {
  ss_->setStartAndGoalStates(at(*ss_, start()), at(*ss_, goalA()));
  solveAndExpect(start(), goalA());
  auto pdef = std::make_shared<ob::ProblemDefinition>(ss_->getSpaceInformation());
  pdef->setStartAndGoalStates(at(*ss_, start()), at(*ss_, goalB()));
  auto planner = ss_->getPlanner();
  planner->setProblemDefinition(pdef);
  ASSERT_EQ(planner->solve(5.0), ob::PlannerStatus::EXACT_SOLUTION);
  auto path = std::dynamic_pointer_cast<og::PathGeometric>(pdef->getSolutionPath());
  ASSERT_TRUE(path);
  EXPECT_LT(distance(*ss_, path->getStates().back(), at(*ss_, goalB()).get()), 1e-9);
  EXPECT_LT(longestSegment(*ss_, *path), 1.5);
}

std::string caseName(const ::testing::TestParamInfo<Case>& info) {
  return info.param.planner + "_" + std::to_string(info.param.dimension) + "D";
}

INSTANTIATE_TEST_SUITE_P(GraphPlanners, ChangingProblems,
                         ::testing::Values(Case{"POSH", 2}, Case{"GPMP2", 2}, Case{"GPMPGraph", 2},
                                           Case{"POSH", 3}, Case{"GPMP2", 3}, Case{"GPMPGraph", 3}),
                         caseName);

// A goal region that counts its samples: the graph's goal is drawn once per problem and goal
// object, not at every solve (an online loop's goal would jump at every step).
class CountingRegion : public ob::GoalSampleableRegion {
 public:
  CountingRegion(const ob::SpaceInformationPtr& si, std::vector<double> centre)
      : ob::GoalSampleableRegion(si), centre_(std::move(centre)) {
    setThreshold(0.3);
  }
  double distanceGoal(const ob::State* s) const override {
    const auto* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
    double d2 = 0;
    for (std::size_t k = 0; k < centre_.size(); ++k)
      d2 += (v[k] - centre_[k]) * (v[k] - centre_[k]);
    return std::sqrt(d2);
  }
  void sampleGoal(ob::State* s) const override {
    ++samples;
    auto* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
    // A different point of the region every call, as a random sampler would give.
    for (std::size_t k = 0; k < centre_.size(); ++k) v[k] = centre_[k] + 0.1 * ((samples % 3) - 1);
  }
  unsigned int maxSampleCount() const override { return 1000; }
  mutable int samples = 0;

 private:
  std::vector<double> centre_;
};

TEST(ChangingGoalRegion, IsSampledOncePerProblem) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  for (const std::string name : {"POSH", "GPMP2", "GPMPGraph"}) {
    SCOPED_TRACE(name);
    auto ss = setup2d();
    ss->setPlanner(posh::planners::allocatePlanner(name, ss->getSpaceInformation()));
    ss->getPlanner()->params().setParam("prediction", "none");
    ss->setStartState(at(*ss, {1.0, 1.0}));
    auto region = std::make_shared<CountingRegion>(ss->getSpaceInformation(),
                                                   std::vector<double>{14.5, 10.0});
    ss->setGoal(region);
    ASSERT_EQ(ss->solve(5.0), ob::PlannerStatus::EXACT_SOLUTION);
    ASSERT_EQ(ss->solve(5.0), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_EQ(region->samples, 1);
    // A new region object is a new goal: sampled again, and planned for.
    auto other =
        std::make_shared<CountingRegion>(ss->getSpaceInformation(), std::vector<double>{14.5, 1.0});
    ss->setGoal(other);
    ss->getProblemDefinition()->clearSolutionPaths();
    ASSERT_EQ(ss->solve(5.0), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_EQ(other->samples, 1);
    EXPECT_LT(other->distanceGoal(ss->getSolutionPath().getStates().back()), 0.3);
    EXPECT_LT(longestSegment(*ss, ss->getSolutionPath()), 1.5);
  }
}

// setup() that cannot succeed says why and solve() answers ABORT, not CRASH.
TEST(FailedSetup, ReturnsAbortWithTheReason) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  auto space = std::make_shared<ob::RealVectorStateSpace>(4);  // the graph planners take 2 or 3
  space->setBounds(0.0, 1.0);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker([](const ob::State*) { return true; });
  si->setup();
  for (const std::string name : {"POSH", "GPMP2", "GPMPGraph"}) {
    SCOPED_TRACE(name);
    auto planner = posh::planners::allocatePlanner(name, si);
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    ob::ScopedState<> s(si), g(si);
    for (int k = 0; k < 4; ++k) {
      s[k] = 0.1;
      g[k] = 0.9;
    }
    pdef->setStartAndGoalStates(s, g);
    planner->setProblemDefinition(pdef);
    planner->setup();
    const auto& graph = dynamic_cast<const posh::planners::GraphPlanner&>(*planner);
    EXPECT_NE(graph.setupError().find("dimension 2 or 3"), std::string::npos) << graph.setupError();
    EXPECT_EQ(planner->solve(1.0), ob::PlannerStatus::ABORT);
  }
}

}  // namespace
