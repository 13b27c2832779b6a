// OMPL's planner conventions, checked the way an OMPL app relies on them: POSH, GPMP2 and
// GPMPGraph allocated by name next to RRTConnect, with three kinds of validity checker. Every
// returned path must pass the space information's own checks (bounds, PathGeometric::check(),
// si->checkMotion per segment), start at the start state itself, and an approximate answer
// must be a valid path that stops short, with its distance to the goal as the difference.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <map>

#include <ompl/base/PlannerData.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include "Environments.h"
#include "TestTime.h"
#include "posh/planners/PlannerRegistry.h"

namespace ob = ompl::base;
namespace og = ompl::geometric;
using posh::conventions::CheckerKind;
using posh::conventions::Environment;

namespace {

constexpr int kRuns = 10;           // start/goal pairs per environment
constexpr double kTimeLimit = 2.0;  // [s] per solve

struct Outcome {
  int exact = 0, approximate = 0, failed = 0;
};

ob::ProblemDefinitionPtr makeProblem(const Environment& env, const Eigen::Vector2d& s,
                                     const Eigen::Vector2d& g) {
  auto pdef = std::make_shared<ob::ProblemDefinition>(env.si);
  ob::ScopedState<> start(env.si), goal(env.si);
  start[0] = s.x();
  start[1] = s.y();
  goal[0] = g.x();
  goal[1] = g.y();
  pdef->setStartAndGoalStates(start, goal, 0.05);
  return pdef;
}

ob::PlannerPtr makePlanner(const Environment& env, const std::string& name) {
  ob::PlannerPtr planner = posh::planners::allocatePlanner(name, env.si);
  std::map<std::string, std::string> params;
  if (name != "RRTConnect") params.insert(env.params.begin(), env.params.end());
  posh::planners::applyParameters(*planner, params);
  return planner;
}

// Every OMPL convention a returned solution must meet; `what` names the case in failures.
void expectConventions(const Environment& env, const ob::ProblemDefinitionPtr& pdef,
                       const ob::PlannerPtr& planner, ob::PlannerStatus status,
                       const std::string& what) {
  if (status != ob::PlannerStatus::EXACT_SOLUTION &&
      status != ob::PlannerStatus::APPROXIMATE_SOLUTION) {
    EXPECT_FALSE(pdef->hasSolution()) << what;
    return;
  }
  ASSERT_TRUE(pdef->hasSolution()) << what;
  const bool exact = status == ob::PlannerStatus::EXACT_SOLUTION;
  EXPECT_EQ(pdef->hasExactSolution(), exact) << what;
  auto path = std::dynamic_pointer_cast<og::PathGeometric>(pdef->getSolutionPath());
  ASSERT_TRUE(path) << what;
  ASSERT_GE(path->getStateCount(), 1u) << what;
  const ob::SpaceInformationPtr& si = env.si;
  for (std::size_t i = 0; i < path->getStateCount(); ++i) {
    ASSERT_TRUE(si->satisfiesBounds(path->getState(i))) << what << ": state " << i;
  }
  EXPECT_TRUE(path->check()) << what;
  for (std::size_t i = 0; i + 1 < path->getStateCount(); ++i) {
    ASSERT_TRUE(si->checkMotion(path->getState(i), path->getState(i + 1)))
        << what << ": segment " << i << " of " << path->getStateCount() - 1;
  }
  // The start state itself, not a state near it.
  EXPECT_TRUE(si->equalStates(path->getState(0), pdef->getStartState(0))) << what;
  const auto* goal = pdef->getGoal()->as<ob::GoalState>();
  const double to_goal = goal->distanceGoal(path->getStates().back());
  if (exact) {
    EXPECT_TRUE(goal->isSatisfied(path->getStates().back())) << what;
  } else {
    EXPECT_FALSE(goal->isSatisfied(path->getStates().back())) << what;
    EXPECT_NEAR(pdef->getSolutionDifference(), to_goal, 1e-9) << what;
  }
  if (planner->getName() != "RRTConnect") {
    // Costs through OMPL are path lengths (no objective set), not the graph's factor cost.
    const auto& props = planner->getPlannerProgressProperties();
    const double best_cost = std::stod(props.at("best cost REAL")());
    EXPECT_NEAR(best_cost, path->length(), 1e-6 * (1.0 + path->length())) << what;
  }
}

Outcome runCell(const Environment& env, const std::string& name) {
  Outcome out;
  for (std::size_t q = 0; q < env.queries.size(); ++q) {
    auto pdef = makeProblem(env, env.queries[q].first, env.queries[q].second);
    ob::PlannerPtr planner = makePlanner(env, name);
    planner->setProblemDefinition(pdef);
    planner->setup();
    const ob::PlannerStatus status = planner->solve(kTimeLimit);
    const std::string what = name + " / " + posh::conventions::kindName(env.kind) + " / query " +
                             std::to_string(q) + " (" + status.asString() + ")";
    expectConventions(env, pdef, planner, status, what);
    if (status == ob::PlannerStatus::EXACT_SOLUTION)
      ++out.exact;
    else if (status == ob::PlannerStatus::APPROXIMATE_SOLUTION)
      ++out.approximate;
    else
      ++out.failed;
  }
  return out;
}

class Conventions : public ::testing::TestWithParam<CheckerKind> {
 protected:
  static void SetUpTestSuite() {
    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
    static const bool seeded = (ompl::RNG::setSeed(3), true);
    (void)seeded;
  }
};

const char* const kPlanners[] = {"POSH", "GPMP2", "GPMPGraph", "RRTConnect"};

}  // namespace

// Success rate per planner; every answer (exact or approximate) meets the conventions.
TEST_P(Conventions, SolutionsPassTheSpaceInformationsOwnChecks) {
  const Environment env = posh::conventions::makeEnvironment(GetParam(), kRuns);
  for (const char* name : kPlanners) {
    const Outcome o = runCell(env, name);
    const int runs = static_cast<int>(env.queries.size());
    std::printf("[ success  ] %-10s %-9s exact %d/%d, approximate %d, none %d\n", name,
                posh::conventions::kindName(env.kind), o.exact, runs, o.approximate, o.failed);
    // Problems with gaps wider than the safety distance: the multi-chain planners and
    // RRTConnect solve nearly all of them; GPMP2 (one chain from the straight line, a local
    // method) is stuck behind a circle in some.
    const int needed = std::string(name) == "GPMP2" ? runs * 3 / 10 : runs * 8 / 10;
    EXPECT_GE(o.exact, needed) << name;
  }
  EXPECT_EQ(env.outside(), 0) << "the app's checker was asked about states outside the bounds";
}

// solve / clear / solve gives a second, equally valid answer; PlannerData tags the start and the
// goal differently.
TEST_P(Conventions, SolveClearSolve) {
  const Environment env = posh::conventions::makeEnvironment(GetParam(), 1);
  for (const char* name : {"POSH", "GPMP2", "GPMPGraph"}) {
    auto pdef = makeProblem(env, env.queries[0].first, env.queries[0].second);
    ob::PlannerPtr planner = makePlanner(env, name);
    planner->setProblemDefinition(pdef);
    planner->setup();
    ob::PlannerStatus status = planner->solve(kTimeLimit);
    expectConventions(env, pdef, planner, status, std::string(name) + " first");
    ob::PlannerData data(env.si);
    planner->getPlannerData(data);
    ASSERT_EQ(data.numStartVertices(), 1u) << name;
    ASSERT_EQ(data.numGoalVertices(), 1u) << name;
    EXPECT_NE(data.getStartVertex(0).getTag(), data.getGoalVertex(0).getTag()) << name;
    planner->clear();
    pdef->clearSolutionPaths();
    status = planner->solve(kTimeLimit);
    expectConventions(env, pdef, planner, status, std::string(name) + " after clear");
    EXPECT_TRUE(status == ob::PlannerStatus::EXACT_SOLUTION ||
                status == ob::PlannerStatus::APPROXIMATE_SOLUTION)
        << name << ": " << status.asString();
  }
  EXPECT_EQ(env.outside(), 0);
}

// A condition that is already true: an answer at once, TIMEOUT or a valid approximate path.
// Then a 1 ms limit. Bounds are loose (the suite runs on loaded machines) and scaled for sanitizer
// builds (TestTime.h); perf_termination measures the overshoot itself.
TEST_P(Conventions, TerminatedConditionReturnsPromptly) {
  const Environment env = posh::conventions::makeEnvironment(GetParam(), 1);
  for (const char* name : {"POSH", "GPMP2", "GPMPGraph"}) {
    for (const double limit : {0.0, 1e-3}) {
      auto pdef = makeProblem(env, env.queries[0].first, env.queries[0].second);
      ob::PlannerPtr planner = makePlanner(env, name);
      planner->setProblemDefinition(pdef);
      planner->setup();
      const auto t0 = std::chrono::steady_clock::now();
      const ob::PlannerStatus status =
          limit == 0.0 ? planner->solve(ob::plannerAlwaysTerminatingCondition())
                       : planner->solve(ob::timedPlannerTerminationCondition(limit));
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      const std::string what = std::string(name) + " limit " + std::to_string(limit);
      EXPECT_LT(ms, posh::test::wallClockBound(50.0)) << what;
      if (limit == 0.0) {
        EXPECT_TRUE(status == ob::PlannerStatus::TIMEOUT ||
                    status == ob::PlannerStatus::APPROXIMATE_SOLUTION)
            << what << ": " << status.asString();
      }
      expectConventions(env, pdef, planner, status, what);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Checkers, Conventions,
                         ::testing::Values(CheckerKind::Scene, CheckerKind::Clearance,
                                           CheckerKind::Grid),
                         [](const ::testing::TestParamInfo<CheckerKind>& info) {
                           return std::string(posh::conventions::kindName(info.param));
                         });

namespace {

// Clearance that is 0.3 m optimistic: isValid says the true clearance must be positive, so a
// plan that only keeps the reported clearance positive penetrates by up to 0.3 m.
class OptimisticChecker : public ob::StateValidityChecker {
 public:
  explicit OptimisticChecker(const ob::SpaceInformationPtr& si) : ob::StateValidityChecker(si) {
    specs_.clearanceComputationType = ob::StateValidityCheckerSpecs::APPROXIMATE;
  }
  bool isValid(const ob::State* s) const override { return truth(s) > 0.0; }
  double clearance(const ob::State* s) const override { return truth(s) + 0.3; }

 private:
  static double truth(const ob::State* s) {
    const auto* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
    return std::hypot(v[0] - 5.0, v[1] - 5.0) - 2.0;
  }
};

}  // namespace

// The graph's distances say "collision-free", the app's checker says no: the planner must not
// report EXACT for that path. It repairs it (denser checks, larger margin) or answers with a
// valid prefix.
TEST(ConventionsRepair, AGraphFeasiblePlanThatTheCheckerRejectsIsNotExact) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  Environment env;
  env.kind = CheckerKind::Clearance;
  env.si = posh::conventions::boxSpace(0, 0, 10, 10);
  env.si->setStateValidityChecker(std::make_shared<OptimisticChecker>(env.si));
  env.si->setup();
  int exact = 0;
  for (const char* name : {"POSH", "GPMP2", "GPMPGraph"}) {
    auto pdef = makeProblem(env, Eigen::Vector2d(1, 4.2), Eigen::Vector2d(9, 5.6));
    ob::PlannerPtr planner = posh::planners::allocatePlanner(name, env.si);
    // A margin below the error: the optimum keeps 0.1 m of reported clearance, inside the true
    // obstacle.
    posh::planners::applyParameters(*planner, {{"safety_distance", "0.1"}});
    planner->setProblemDefinition(pdef);
    planner->setup();
    const ob::PlannerStatus status = planner->solve(kTimeLimit);
    expectConventions(env, pdef, planner, status, name);
    exact += status == ob::PlannerStatus::EXACT_SOLUTION ? 1 : 0;
  }
  // The repair works here (a 0.3 m error, margin steps of 0.1 m): every planner gets an exact
  // answer out of it, in its third round.
  EXPECT_EQ(exact, 3);
}
