#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <memory>
#include <random>
#include <utility>

#include "SolverTestFactors.h"
#include "posh/solver/LevenbergMarquardt.h"
#include "posh/solver/Problem.h"

namespace {

using namespace posh::solver;
using namespace posh::solver::testing;

void expectHistoryNonIncreasing(const LevenbergMarquardtSummary& s) {
  ASSERT_EQ(s.cost_history.size(), static_cast<std::size_t>(s.accepted_steps) + 1);
  for (std::size_t i = 1; i < s.cost_history.size(); ++i)
    EXPECT_LE(s.cost_history[i], s.cost_history[i - 1]) << "step " << i;
  EXPECT_EQ(s.cost_history.front(), s.initial_cost);
  EXPECT_EQ(s.cost_history.back(), s.final_cost);
}

// Random linear least squares on a chain of 3-blocks, with unary and binary factors.
void buildLinearProblem(Problem& p, std::mt19937& rng) {
  std::normal_distribution<double> g;
  const int n = p.blockDim();
  const int num = 6;
  for (Key k = 0; k < num; ++k)
    p.addVariable(k, Eigen::VectorXd::NullaryExpr(n, [&] { return g(rng); }));
  auto rnd = [&](int r, int c) {
    return Eigen::MatrixXd::NullaryExpr(r, c, [&] { return g(rng); });
  };
  for (Key k = 0; k < num; ++k) {
    p.addFactor(std::make_shared<LinearFactor>(std::vector<Key>{k},
                                               std::vector<Eigen::MatrixXd>{rnd(n, n)}, rnd(n, 1)));
    if (k + 1 < num)
      p.addFactor(std::make_shared<LinearFactor>(
          std::vector<Key>{k + 1, k}, std::vector<Eigen::MatrixXd>{rnd(n + 1, n), rnd(n + 1, n)},
          rnd(n + 1, 1)));
  }
}

TEST(LevenbergMarquardt, LinearProblemSolvedInOneStep) {
  std::mt19937 rng(3);
  Problem p(3);
  buildLinearProblem(p, rng);
  Eigen::MatrixXd J;
  Eigen::VectorXd e;
  denseJacobian(p, J, e);
  // e(x) = e0 + J (x - x0): the dense normal-equation optimum.
  const Eigen::VectorXd x0 = p.values().data();
  const Eigen::VectorXd xstar = x0 - (J.transpose() * J).ldlt().solve(J.transpose() * e);
  const double cost_star = 0.5 * (e + J * (xstar - x0)).squaredNorm();

  LevenbergMarquardtOptions o;
  o.lambda_initial = 1e-15;  // Gauss-Newton in effect
  o.lambda_min = 1e-15;
  LevenbergMarquardt lm(o);
  const auto s = lm.optimize(p);
  ASSERT_GE(s.accepted_steps, 1);
  EXPECT_NEAR(s.cost_history[1], cost_star, 1e-9 * (1.0 + cost_star));
  EXPECT_LT((p.values().data() - xstar).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_TRUE(s.converged()) << toString(s.termination);
  EXPECT_LE(s.iterations, 3);
  expectHistoryNonIncreasing(s);
}

class RosenbrockTest : public ::testing::TestWithParam<std::tuple<DampingMode, LambdaPolicy>> {};

TEST_P(RosenbrockTest, ConvergesToOptimumAndNeverRaisesCost) {
  Problem p(2);
  p.addVariable(0, Eigen::Vector2d(-1.2, 1.0));
  p.addFactor(std::make_shared<RosenbrockFactor>(0));
  LevenbergMarquardtOptions o;
  o.damping = std::get<0>(GetParam());
  o.lambda_policy = std::get<1>(GetParam());
  o.relative_tolerance = 1e-14;
  o.absolute_tolerance = 1e-20;
  o.max_iterations = 200;
  LevenbergMarquardt lm(o);
  const auto s = lm.optimize(p);
  EXPECT_TRUE(s.converged()) << s.report();
  EXPECT_NEAR(p.value(0)[0], 1.0, 1e-6);
  EXPECT_NEAR(p.value(0)[1], 1.0, 1e-6);
  EXPECT_LT(s.final_cost, 1e-12);
  expectHistoryNonIncreasing(s);
}

INSTANTIATE_TEST_SUITE_P(
    Modes, RosenbrockTest,
    ::testing::Combine(::testing::Values(DampingMode::Marquardt, DampingMode::Identity),
                       ::testing::Values(LambdaPolicy::Fixed, LambdaPolicy::Nielsen,
                                         LambdaPolicy::GainRatio, LambdaPolicy::RejectedFloor)));

// One LM step from x = 0 on e = exp(x) - b, Marquardt damping, lambda_initial 1e-3 and no floor.
// The expected lambda after the step follows from the gain ratio rho computed here by hand:
// H = J^2 = 1, g = e0, dx = -g / (H (1 + lambda)), model decrease 0.5 (lambda H dx^2 - g dx).
struct OneStep {
  double rho = 0.0;
  bool accepted = false;
  double lambda_after = 0.0;  // what the LM reports
};
OneStep oneExpStep(double b, LambdaPolicy policy) {
  const double lambda = 1e-3;
  Problem p(1);
  p.addVariable(0, Eigen::VectorXd::Zero(1));
  p.addFactor(std::make_shared<ExpFactor>(0, b));
  LevenbergMarquardtOptions o;
  o.lambda_policy = policy;
  o.lambda_initial = lambda;
  o.lambda_min = 1e-12;
  o.max_iterations = 1;
  o.relative_tolerance = 0.0;
  LevenbergMarquardt lm(o);
  const auto s = lm.optimize(p);
  const double e0 = 1.0 - b;
  const double dx = -e0 / (1.0 + lambda);
  const double e1 = std::exp(dx) - b;
  const double model = 0.5 * (lambda * dx * dx - e0 * dx);
  OneStep out;
  out.rho = (0.5 * e0 * e0 - 0.5 * e1 * e1) / model;
  out.accepted = s.accepted_steps == 1;
  out.lambda_after = s.final_lambda;
  EXPECT_EQ(s.iterations, 1);
  EXPECT_DOUBLE_EQ(s.initial_lambda, lambda);
  return out;
}

TEST(LevenbergMarquardt, GainRatioLowersDampingOnlyAsFarAsTheStepVouchesFor) {
  // b = 1.1: nearly linear, rho ~ 1; b = 2: rho ~ 0.48; b = 2.2: accepted with rho ~ 0.13;
  // b = 3: the step raises the cost.
  const OneStep good = oneExpStep(1.1, LambdaPolicy::GainRatio);
  ASSERT_TRUE(good.accepted);
  ASSERT_GE(good.rho, 0.75);
  EXPECT_NEAR(good.lambda_after, 1e-4, 1e-18);
  const OneStep fair = oneExpStep(2.0, LambdaPolicy::GainRatio);
  ASSERT_TRUE(fair.accepted);
  ASSERT_TRUE(fair.rho >= 0.25 && fair.rho < 0.75) << fair.rho;
  EXPECT_NEAR(fair.lambda_after, 1e-3 * std::sqrt(0.1), 1e-15);
  const OneStep poor = oneExpStep(2.2, LambdaPolicy::GainRatio);
  ASSERT_TRUE(poor.accepted);
  ASSERT_TRUE(poor.rho > 0.0 && poor.rho < 0.25) << poor.rho;
  EXPECT_DOUBLE_EQ(poor.lambda_after, 1e-3);
  const OneStep bad = oneExpStep(3.0, LambdaPolicy::GainRatio);
  ASSERT_FALSE(bad.accepted);
  EXPECT_NEAR(bad.lambda_after, 1e-2, 1e-16);
  // Fixed lowers it tenfold whatever the ratio.
  EXPECT_NEAR(oneExpStep(2.2, LambdaPolicy::Fixed).lambda_after, 1e-4, 1e-18);
}

// The damping after `steps` LM step attempts from x = 0 on e = exp(x) - 2.5, Marquardt damping,
// lambda_initial 1e-2, no floor, next to the steps computed here by hand (RejectedFloorTest).
struct ExpRun {
  double lambda_after = 0.0;
  int accepted = 0;
};
ExpRun expRun(int steps, LambdaPolicy policy) {
  Problem p(1);
  p.addVariable(0, Eigen::VectorXd::Zero(1));
  p.addFactor(std::make_shared<ExpFactor>(0, 2.5));
  LevenbergMarquardtOptions o;
  o.lambda_policy = policy;
  o.lambda_initial = 1e-2;
  o.lambda_min = 1e-12;
  o.max_iterations = steps;
  o.relative_tolerance = 0.0;
  LevenbergMarquardt lm(o);
  const auto s = lm.optimize(p);
  EXPECT_EQ(s.iterations, steps);
  return {s.final_lambda, s.accepted_steps};
}

// One Marquardt-damped step from x on e = exp(x) - b: its actual decrease and gain ratio.
struct HandStep {
  double x_after = 0.0, decrease = 0.0, rho = 0.0;
};
HandStep handStep(double x, double b, double lambda) {
  const double j = std::exp(x), e = j - b;
  const double dx = -e / (j * (1.0 + lambda));  // (H + lambda H) dx = -J e, H = J^2
  const double e1 = std::exp(x + dx) - b;
  const double model = 0.5 * (lambda * j * j * dx * dx - j * e * dx);
  return {x + dx, 0.5 * e * e - 0.5 * e1 * e1, (0.5 * e * e - 0.5 * e1 * e1) / model};
}

TEST(LevenbergMarquardt, RejectedFloorDoesNotReturnToARejectedDampingUntilAStepIsGood) {
  // By hand: at 1e-2 the first step raises the cost; at 1e-1 it is accepted with a poor ratio;
  // the next step at 1e-1 is accepted with a good one.
  const HandStep first = handStep(0.0, 2.5, 1e-2);
  ASSERT_LT(first.decrease, 0.0);
  const HandStep second = handStep(0.0, 2.5, 1e-1);
  ASSERT_GT(second.decrease, 0.0);
  ASSERT_LT(second.rho, 0.75);
  const HandStep third = handStep(second.x_after, 2.5, 1e-1);
  ASSERT_GT(third.decrease, 0.0);
  ASSERT_GE(third.rho, 0.75);
  // Fixed goes back to the rejected 1e-2 after the poor step; RejectedFloor stays at 1e-1.
  EXPECT_NEAR(expRun(2, LambdaPolicy::Fixed).lambda_after, 1e-2, 1e-17);
  const ExpRun floor2 = expRun(2, LambdaPolicy::RejectedFloor);
  EXPECT_EQ(floor2.accepted, 1);
  EXPECT_NEAR(floor2.lambda_after, 1e-1, 1e-16);
  // The good step forgets the floor: lowered tenfold as Fixed would.
  const ExpRun floor3 = expRun(3, LambdaPolicy::RejectedFloor);
  EXPECT_EQ(floor3.accepted, 2);
  EXPECT_NEAR(floor3.lambda_after, 1e-2, 1e-17);
  // Before any rejection it is Fixed: a single good step from 1e-1 lowers it tenfold.
  EXPECT_NEAR(oneExpStep(1.1, LambdaPolicy::RejectedFloor).lambda_after, 1e-4, 1e-18);
}

// Three unknown 2D points located by exact ranges to four anchors (pinned by tight priors) and
// to each other: the optimum is the truth with zero cost.
struct RangeProblem {
  std::vector<Eigen::Vector2d> truth;
  void build(Problem& p) {
    const std::vector<Eigen::Vector2d> anchors{{0, 0}, {10, 0}, {10, 10}, {0, 10}};
    truth = {{2, 3}, {7, 4}, {5, 8}};
    for (std::size_t a = 0; a < anchors.size(); ++a) {
      p.addVariable(100 + a, anchors[a]);
      p.addFactor(std::make_shared<TestPrior>(100 + a, anchors[a], 1e-3));
    }
    const std::vector<Eigen::Vector2d> guess{{3, 1}, {8, 6}, {4, 6}};
    for (std::size_t i = 0; i < truth.size(); ++i) {
      p.addVariable(i, guess[i]);
      for (std::size_t a = 0; a < anchors.size(); ++a)
        p.addFactor(std::make_shared<RangeFactor>(i, 100 + a, (truth[i] - anchors[a]).norm(), 0.1));
      for (std::size_t j = 0; j < i; ++j)
        p.addFactor(std::make_shared<RangeFactor>(i, j, (truth[i] - truth[j]).norm(), 0.1));
    }
  }
};

TEST(LevenbergMarquardt, RangeLocalisationConverges) {
  Problem p(2);
  RangeProblem rp;
  rp.build(p);
  LevenbergMarquardtOptions o;
  o.relative_tolerance = 1e-12;
  LevenbergMarquardt lm(o);
  const auto s = lm.optimize(p);
  EXPECT_TRUE(s.converged()) << s.report();
  for (std::size_t i = 0; i < rp.truth.size(); ++i)
    EXPECT_LT((p.value(i) - rp.truth[i]).norm(), 1e-6) << i;
  expectHistoryNonIncreasing(s);
}

TEST(LevenbergMarquardt, BackEndsAgreeOnTheSolution) {
  // Same problems, same options, different back-ends: the iterates must agree (a fixed number of
  // iterations compares whole trajectories, not just optima).
  std::vector<std::vector<Eigen::VectorXd>> solutions;  // [back-end][problem]
  for (const std::string& name : linearSolverNames()) {
    LevenbergMarquardtOptions o;
    o.linear_solver = name;
    o.relative_tolerance = 0.0;
    o.max_iterations = 8;
    LevenbergMarquardt lm(o);
    solutions.emplace_back();
    Problem linear(3);
    std::mt19937 rng(11);
    buildLinearProblem(linear, rng);
    lm.optimize(linear);
    solutions.back().push_back(linear.values().data());
    Problem ranges(2);
    RangeProblem rp;
    rp.build(ranges);
    lm.optimize(ranges);
    solutions.back().push_back(ranges.values().data());
  }
  for (std::size_t b = 1; b < solutions.size(); ++b)
    for (std::size_t i = 0; i < solutions[b].size(); ++i)
      EXPECT_LT((solutions[b][i] - solutions[0][i]).cwiseAbs().maxCoeff(), 1e-8)
          << linearSolverNames()[b] << " problem " << i;
}

TEST(LevenbergMarquardt, UnconstrainedVariableDoesNotBreakTheSolve) {
  Problem p(2);
  p.addVariable(0, Eigen::Vector2d(-1.2, 1.0));
  p.addVariable(1, Eigen::Vector2d(3.0, 4.0));  // no factor touches it: zero block in J^T J
  p.addFactor(std::make_shared<RosenbrockFactor>(0));
  for (const std::string& name : linearSolverNames()) {
    p.value(0) = Eigen::Vector2d(-1.2, 1.0);
    LevenbergMarquardtOptions o;
    o.linear_solver = name;
    o.relative_tolerance = 1e-12;
    LevenbergMarquardt lm(o);
    const auto s = lm.optimize(p);
    EXPECT_TRUE(p.values().data().allFinite()) << name;
    EXPECT_EQ(p.value(1), Eigen::Vector2d(3.0, 4.0)) << name;
    EXPECT_NEAR(p.value(0)[0], 1.0, 1e-4) << name;
    expectHistoryNonIncreasing(s);
  }
}

TEST(LevenbergMarquardt, NonPositiveDefiniteSystemRaisesLambdaAndRetries) {
  // One range between two free points: J^T J has rank 1 in 4 unknowns. With lambda * I at
  // lambda = 1e-300 the damped matrix is numerically singular, so the first factorisations fail.
  for (const std::string& name : linearSolverNames()) {
    Problem p(2);
    p.addVariable(0, Eigen::Vector2d(0.0, 0.0));
    p.addVariable(1, Eigen::Vector2d(1.0, 0.0));
    p.addFactor(std::make_shared<RangeFactor>(0, 1, 2.0, 1.0));
    LevenbergMarquardtOptions o;
    o.linear_solver = name;
    o.damping = DampingMode::Identity;
    o.lambda_initial = o.lambda_min = 1e-300;
    o.lambda_up = 1e10;
    LevenbergMarquardt lm(o);
    const auto s = lm.optimize(p);
    EXPECT_GT(s.failed_factorizations, 0) << name;
    EXPECT_TRUE(p.values().data().allFinite()) << name;
    EXPECT_TRUE(std::isfinite(s.final_cost));
    EXPECT_NEAR((p.value(0) - p.value(1)).norm(), 2.0, 1e-4) << name << " " << s.report();
    expectHistoryNonIncreasing(s);
  }
}

TEST(LevenbergMarquardt, NanFactorsNeverLeakIntoValues) {
  Problem p(2);
  p.addVariable(0, Eigen::Vector2d(1.0, 2.0));
  p.addFactor(std::make_shared<NanFactor>(0, 2));
  LevenbergMarquardt lm;
  const auto s = lm.optimize(p);
  EXPECT_EQ(s.termination, TerminationReason::InvalidInitial);
  EXPECT_EQ(p.value(0), Eigen::Vector2d(1.0, 2.0));
  EXPECT_EQ(s.iterations, 0);
}

TEST(LevenbergMarquardt, NonFiniteTrialCostsAreRejected) {
  // 10 (sqrt(x) - 1) from x = 9: the Gauss-Newton step jumps to x = -3 where the cost is NaN.
  Problem p(2);
  p.addVariable(0, Eigen::Vector2d(9.0, 0.0));
  p.addFactor(std::make_shared<SqrtFactor>(0));
  p.addFactor(std::make_shared<TestPrior>(0, Eigen::Vector2d::Zero(), 1.0));
  LevenbergMarquardtOptions o;
  o.damping = DampingMode::Identity;
  o.lambda_initial = 1e-8;
  LevenbergMarquardt lm(o);
  const auto s = lm.optimize(p);
  EXPECT_TRUE(p.values().data().allFinite());
  EXPECT_TRUE(std::isfinite(s.final_cost));
  EXPECT_GT(s.iterations, s.accepted_steps);  // at least one rejection
  EXPECT_GT(p.value(0)[0], 0.5);
  expectHistoryNonIncreasing(s);
}

TEST(LevenbergMarquardt, ShouldStopIsHonouredBetweenIterations) {
  Problem p(2);
  p.addVariable(0, Eigen::Vector2d(-1.2, 1.0));
  p.addFactor(std::make_shared<RosenbrockFactor>(0));
  int calls = 0;
  LevenbergMarquardtOptions o;
  o.relative_tolerance = 0.0;
  // Polled three times before the first iteration (pattern, linearisation, analysis), then
  // once per iteration: true at the sixth poll stops after two iterations.
  o.should_stop = [&calls] { return ++calls >= 6; };
  LevenbergMarquardt lm(o);
  const auto s = lm.optimize(p);
  EXPECT_EQ(s.termination, TerminationReason::Terminated);
  EXPECT_EQ(s.iterations, 2);
  EXPECT_EQ(calls, 6);
  EXPECT_LE(s.final_cost, s.initial_cost);
  EXPECT_EQ(toString(s.termination), "terminated");
}

TEST(LevenbergMarquardt, ShouldStopIsHonouredBeforeTheFirstLinearisation) {
  Problem p(2);
  p.addVariable(0, Eigen::Vector2d(-1.2, 1.0));
  p.addFactor(std::make_shared<RosenbrockFactor>(0));
  for (int stop_at = 1; stop_at <= 3; ++stop_at) {
    int calls = 0;
    LevenbergMarquardtOptions o;
    o.should_stop = [&calls, stop_at] { return ++calls >= stop_at; };
    LevenbergMarquardt lm(o);
    const auto s = lm.optimize(p);
    EXPECT_EQ(s.termination, TerminationReason::Terminated) << stop_at;
    EXPECT_EQ(s.iterations, 0) << stop_at;
    // Stopped before the analysis (and, at the first two polls, before any linearisation).
    EXPECT_FALSE(s.analyzed) << stop_at;
    if (stop_at <= 2) {
      EXPECT_EQ(s.time_linearize, 0.0) << stop_at;
    }
    EXPECT_TRUE(p.value(0).isApprox(Eigen::Vector2d(-1.2, 1.0))) << stop_at;
  }
}

TEST(LevenbergMarquardt, ShouldStopInterruptsALongLinearisation) {
  // 64 factors: the linearisation polls after every 32, so the third poll comes from inside
  // the first linearisation, which then ends the call.
  Problem p(2);
  for (int i = 0; i < 64; ++i) {
    p.addVariable(i, Eigen::Vector2d(-1.2, 1.0));
    p.addFactor(std::make_shared<RosenbrockFactor>(i));
  }
  int calls = 0;
  LevenbergMarquardtOptions o;
  o.should_stop = [&calls] { return ++calls >= 3; };
  LevenbergMarquardt lm(o);
  const auto s = lm.optimize(p);
  EXPECT_EQ(s.termination, TerminationReason::Terminated);
  EXPECT_EQ(s.iterations, 0);
  EXPECT_FALSE(s.analyzed);
  EXPECT_EQ(calls, 4);  // the interrupted linearisation's poll, then LM's own confirmation
  // The hook is gone after the call: a plain linearisation runs to the end.
  calls = -1000;
  EXPECT_TRUE(std::isfinite(p.normalEquations().linearize(p.valueData())));
  EXPECT_EQ(calls, -1000);
}

TEST(LevenbergMarquardt, RemoveAndAddVariablesResolvesAndRebuildsPatternOnlyThen) {
  // Linear chain x_{k+1} - x_k = d_k with a prior on x_0: the optimum is the running sum.
  const int n = 2;
  auto between = [n](Key a, Key b, const Eigen::Vector2d& d) {
    return std::make_shared<LinearFactor>(
        std::vector<Key>{a, b},
        std::vector<Eigen::MatrixXd>{-Eigen::MatrixXd::Identity(n, n),
                                     Eigen::MatrixXd::Identity(n, n)},
        d);
  };
  Problem p(n);
  p.addVariable(0, Eigen::Vector2d::Zero());
  p.addFactor(std::make_shared<TestPrior>(0, Eigen::Vector2d(1, 1), 1e-4));
  for (Key k = 1; k <= 4; ++k) {
    p.addVariable(k, Eigen::Vector2d::Zero());
    p.addFactor(between(k - 1, k, Eigen::Vector2d(1.0, 0.5)));
  }
  LevenbergMarquardt lm;
  auto s = lm.optimize(p);
  EXPECT_TRUE(s.pattern_rebuilt);
  EXPECT_TRUE(s.analyzed);
  EXPECT_NEAR(p.value(4)[0], 5.0, 1e-6);
  EXPECT_EQ(p.patternBuilds(), 1u);

  // Re-optimising after only a value change reuses pattern and analysis.
  p.value(3) = Eigen::Vector2d(-7.0, 2.0);
  s = lm.optimize(p);
  EXPECT_FALSE(s.pattern_rebuilt);
  EXPECT_FALSE(s.analyzed);
  EXPECT_EQ(p.patternBuilds(), 1u);
  EXPECT_EQ(lm.analyses(), 1u);
  EXPECT_NEAR(p.value(3)[0], 4.0, 1e-6);

  // Replace x_4 by a branch 3 -> 10 -> 11 with different offsets.
  EXPECT_EQ(p.removeVariable(4), 1u);
  p.addVariable(10, Eigen::Vector2d::Zero());
  p.addVariable(11, Eigen::Vector2d::Zero());
  p.addFactor(between(3, 10, Eigen::Vector2d(-2.0, 0.0)));
  p.addFactor(between(10, 11, Eigen::Vector2d(0.0, 3.0)));
  s = lm.optimize(p);
  EXPECT_TRUE(s.pattern_rebuilt);
  EXPECT_TRUE(s.analyzed);
  EXPECT_EQ(p.patternBuilds(), 2u);
  EXPECT_EQ(lm.analyses(), 2u);
  EXPECT_FALSE(p.hasVariable(4));
  EXPECT_NEAR(p.value(10)[0], 2.0, 1e-6);
  EXPECT_NEAR(p.value(11)[0], 2.0, 1e-6);
  EXPECT_NEAR(p.value(11)[1], 1.0 + 1.5 + 3.0, 1e-6);
  expectHistoryNonIncreasing(s);
}

TEST(LevenbergMarquardt, EmptyProblemAndUnknownBackEnd) {
  Problem p(4);
  LevenbergMarquardt lm;
  EXPECT_EQ(lm.optimize(p).termination, TerminationReason::NoVariables);
  LevenbergMarquardtOptions o;
  o.linear_solver = "umfpack";
  try {
    LevenbergMarquardt bad(o);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cholmod_supernodal"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("eigen_ldlt"), std::string::npos);
  }
}

}  // namespace

// Invalid options are refused when the optimiser is made (or given them), naming the field.
TEST(LevenbergMarquardtOptionsValidation, NamesTheField) {
  using posh::solver::LevenbergMarquardt;
  using posh::solver::LevenbergMarquardtOptions;
  EXPECT_NO_THROW(LevenbergMarquardt{LevenbergMarquardtOptions{}});
  struct Case {
    const char* field;
    void (*spoil)(LevenbergMarquardtOptions&);
  };
  const Case cases[] = {
      {"lambda_initial", [](LevenbergMarquardtOptions& o) { o.lambda_initial = 0.0; }},
      {"lambda_initial", [](LevenbergMarquardtOptions& o) { o.lambda_initial = std::nan(""); }},
      {"lambda_up", [](LevenbergMarquardtOptions& o) { o.lambda_up = 0.5; }},
      {"lambda_down", [](LevenbergMarquardtOptions& o) { o.lambda_down = 2.0; }},
      {"lambda_min", [](LevenbergMarquardtOptions& o) { o.lambda_min = -1.0; }},
      {"lambda_max", [](LevenbergMarquardtOptions& o) { o.lambda_max = 1e-9; }},
      {"min_diagonal", [](LevenbergMarquardtOptions& o) { o.min_diagonal = -1.0; }},
      {"max_diagonal", [](LevenbergMarquardtOptions& o) { o.max_diagonal = 1e-9; }},
      {"max_iterations", [](LevenbergMarquardtOptions& o) { o.max_iterations = -1; }},
      {"relative_tolerance",
       [](LevenbergMarquardtOptions& o) { o.relative_tolerance = std::nan(""); }},
      {"absolute_tolerance", [](LevenbergMarquardtOptions& o) { o.absolute_tolerance = -1.0; }},
      {"gradient_tolerance", [](LevenbergMarquardtOptions& o) { o.gradient_tolerance = HUGE_VAL; }},
      {"step_tolerance", [](LevenbergMarquardtOptions& o) { o.step_tolerance = -1e-3; }},
  };
  for (const auto& c : cases) {
    LevenbergMarquardtOptions o;
    c.spoil(o);
    try {
      LevenbergMarquardt lm(o);
      ADD_FAILURE() << c.field << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("LevenbergMarquardtOptions.") + c.field),
                std::string::npos)
          << e.what();
    }
    LevenbergMarquardt lm;
    EXPECT_THROW(lm.setOptions(o), std::invalid_argument) << c.field;
  }
}

// The names are user-visible (LM summaries, `posh plan`): they stay lowercase whatever the
// enumerators are called.
TEST(LevenbergMarquardt, TerminationReasonNamesAreStable) {
  const std::pair<TerminationReason, const char*> names[] = {
      {TerminationReason::ConvergedRelative, "converged_relative"},
      {TerminationReason::ConvergedAbsolute, "converged_absolute"},
      {TerminationReason::ConvergedGradient, "converged_gradient"},
      {TerminationReason::ConvergedStep, "converged_step"},
      {TerminationReason::MaxIterations, "max_iterations"},
      {TerminationReason::Terminated, "terminated"},
      {TerminationReason::LambdaOverflow, "lambda_overflow"},
      {TerminationReason::InvalidInitial, "invalid_initial"},
      {TerminationReason::NoVariables, "no_variables"},
  };
  for (const auto& [reason, name] : names) EXPECT_EQ(toString(reason), name);
}
