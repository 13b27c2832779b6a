#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cstdint>
#include <memory>
#include <random>

#include "SolverTestFactors.h"
#include "posh/solver/LevenbergMarquardt.h"
#include "posh/solver/Problem.h"
#include "posh/solver/Values.h"

namespace {

using namespace posh::solver;
using namespace posh::solver::testing;

void expectAssemblyMatchesDense(Problem& problem) {
  NormalEquations& ne = problem.normalEquations();
  const double cost = ne.linearize(problem.values().data());
  Eigen::MatrixXd J;
  Eigen::VectorXd e;
  denseJacobian(problem, J, e);
  const Eigen::MatrixXd H = J.transpose() * J;
  const Eigen::MatrixXd Hs = Eigen::MatrixXd(ne.matrix()).selfadjointView<Eigen::Upper>();
  EXPECT_LT((Hs - H).cwiseAbs().maxCoeff(), 1e-10 * (1.0 + H.cwiseAbs().maxCoeff()));
  EXPECT_LT((ne.gradient() - J.transpose() * e).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_NEAR(cost, 0.5 * e.squaredNorm(), 1e-10 * (1.0 + cost));
  EXPECT_NEAR(problem.cost(), cost, 1e-10 * (1.0 + cost));
  // Only the upper triangle is stored.
  for (int c = 0; c < ne.matrix().outerSize(); ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(ne.matrix(), c); it; ++it)
      EXPECT_LE(it.row(), it.col());
}

TEST(Values, InsertEraseKeepsBlocksByKey) {
  Values v(3);
  v.insert(10, Eigen::Vector3d(1, 2, 3));
  v.insert(20, Eigen::Vector3d(4, 5, 6));
  v.insert(30, Eigen::Vector3d(7, 8, 9));
  EXPECT_THROW(v.insert(20, Eigen::Vector3d::Zero()), std::invalid_argument);
  EXPECT_THROW(v.insert(40, Eigen::Vector2d::Zero()), std::invalid_argument);
  EXPECT_TRUE(v.erase(10));
  EXPECT_FALSE(v.erase(10));
  EXPECT_EQ(v.size(), 2u);
  EXPECT_EQ(v.data().size(), 6);
  EXPECT_EQ(v.at(20), Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(v.at(30), Eigen::Vector3d(7, 8, 9));
  EXPECT_THROW(v.at(10), std::out_of_range);
  EXPECT_EQ(v.keyAt(v.slot(30)), 30u);
}

TEST(Problem, AddFactorRejectsUnknownKeysAndBadFactors) {
  Problem p(2);
  p.addVariable(1, Eigen::Vector2d::Zero());
  EXPECT_THROW(p.addFactor(std::make_shared<RangeFactor>(1, 2, 1.0, 1.0)), std::invalid_argument);
  EXPECT_THROW(p.addFactor(nullptr), std::invalid_argument);
  EXPECT_THROW(RangeFactor(1, 1, 1.0, 1.0), std::invalid_argument);
  EXPECT_EQ(p.numFactors(), 0u);
}

TEST(NormalEquations, AssemblyMatchesDenseOnRandomGraph) {
  // Random linear factors over 1..3 keys, keys inserted in shuffled order so that a factor's key
  // order and the slot order disagree, for several block sizes (fixed-size and dynamic kernels).
  for (int n : {2, 3, 4, 6}) {
    std::mt19937 rng(42 + n);
    std::normal_distribution<double> g;
    Problem p(n);
    std::vector<Key> keys;
    for (Key k = 0; k < 12; ++k) keys.push_back(100 + 7 * k);
    std::shuffle(keys.begin(), keys.end(), rng);
    for (Key k : keys) p.addVariable(k, Eigen::VectorXd::NullaryExpr(n, [&] { return g(rng); }));
    std::uniform_int_distribution<int> pick(0, 11), nkeys(1, 3), nrows(1, 2 * n);
    for (int f = 0; f < 30; ++f) {
      std::vector<Key> fk;
      const int nk = nkeys(rng);
      while (static_cast<int>(fk.size()) < nk) {
        const Key k = keys[pick(rng)];
        if (std::find(fk.begin(), fk.end(), k) == fk.end()) fk.push_back(k);
      }
      const int rows = nrows(rng);
      std::vector<Eigen::MatrixXd> A;
      for (int k = 0; k < nk; ++k)
        A.push_back(Eigen::MatrixXd::NullaryExpr(rows, n, [&] { return g(rng); }));
      p.addFactor(std::make_shared<LinearFactor>(
          fk, A, Eigen::VectorXd::NullaryExpr(rows, [&] { return g(rng); })));
    }
    SCOPED_TRACE("block size " + std::to_string(n));
    expectAssemblyMatchesDense(p);
  }
}

TEST(NormalEquations, VariableRowCountFactors) {
  Problem p(3);
  p.addVariable(0, Eigen::Vector3d(0, 0, 0));
  p.addVariable(1, Eigen::Vector3d(1, -1, 2));
  p.addFactor(std::make_shared<VariableRowsFactor>(1, 0, 3, 0.5));
  p.addFactor(std::make_shared<TestPrior>(0, Eigen::Vector3d::Zero(), 1.0));
  expectAssemblyMatchesDense(p);  // rows 0 and 2 active
  p.value(1) = Eigen::Vector3d(0, 0, 0.7);
  expectAssemblyMatchesDense(p);  // one row active
  p.value(1) = Eigen::Vector3d(0, 0, 0);
  expectAssemblyMatchesDense(p);  // no row active
  EXPECT_EQ(p.patternBuilds(), 1u);
}

TEST(NormalEquations, PatternRebuiltOnlyOnStructuralChange) {
  Problem p(2);
  for (Key k = 0; k < 5; ++k) p.addVariable(k, Eigen::Vector2d(k, 0));
  for (Key k = 0; k + 1 < 5; ++k) p.addFactor(std::make_shared<RangeFactor>(k, k + 1, 1.0, 1.0));
  p.normalEquations();
  EXPECT_EQ(p.patternBuilds(), 1u);
  p.value(2) = Eigen::Vector2d(2.0, 0.5);
  p.normalEquations().linearize(p.values().data());
  EXPECT_EQ(p.patternBuilds(), 1u);
  EXPECT_EQ(p.removeVariable(2), 2u);  // the two ranges touching 2
  EXPECT_EQ(p.numFactors(), 2u);
  p.addVariable(7, Eigen::Vector2d(2.0, 1.0));
  p.addFactor(std::make_shared<RangeFactor>(1, 7, 1.0, 1.0));
  p.addFactor(std::make_shared<RangeFactor>(7, 3, 1.0, 1.0));
  EXPECT_EQ(p.patternBuilds(), 1u);  // lazily: nothing rebuilt until needed
  expectAssemblyMatchesDense(p);
  EXPECT_EQ(p.patternBuilds(), 2u);
  EXPECT_EQ(p.removeVariable(12345), 0u);
  const auto ids = p.factorsOf(7);
  EXPECT_EQ(ids.size(), 2u);
  EXPECT_TRUE(p.removeFactor(ids[0]));
  EXPECT_FALSE(p.removeFactor(ids[0]));
  const std::uint64_t id = p.normalEquations().patternId();
  expectAssemblyMatchesDense(p);
  // Only a factor went: the pattern (and with it a solver's analysis) is kept, its block of the
  // removed factor now a structural zero.
  EXPECT_EQ(p.patternBuilds(), 2u);
  EXPECT_EQ(p.patternReuses(), 1u);
  EXPECT_EQ(p.normalEquations().patternId(), id);
  // Factors touching a variable go, the variable stays: still the same pattern.
  EXPECT_EQ(p.removeFactorsTouching({3}), 2u);
  EXPECT_TRUE(p.hasVariable(3));
  expectAssemblyMatchesDense(p);
  EXPECT_EQ(p.patternBuilds(), 2u);
  EXPECT_EQ(p.patternReuses(), 2u);
  // A variable removed moves slots: a new pattern.
  p.removeVariable(3);
  expectAssemblyMatchesDense(p);
  EXPECT_EQ(p.patternBuilds(), 3u);
  EXPECT_NE(p.normalEquations().patternId(), id);
}

TEST(NormalEquations, ConstantJacobianPartIsReusedAndRefreshedOnStructuralChange) {
  // Linear factors (constant Jacobians, J^T J formed once per structure) mixed with nonlinear
  // ranges; the assembly must match the dense one at every x, and after factors change.
  Problem p(2);
  for (Key k = 0; k < 6; ++k) p.addVariable(k, Eigen::Vector2d(k, 0.3 * k));
  std::vector<FactorId> linear;
  for (Key k = 0; k + 1 < 6; ++k) {
    p.addFactor(std::make_shared<RangeFactor>(k, k + 1, 1.0, 0.5));
    linear.push_back(p.addFactor(std::make_shared<LinearFactor>(
        std::vector<Key>{k, k + 1},
        std::vector<Eigen::MatrixXd>{Eigen::Matrix2d::Identity(),
                                     -2.0 * Eigen::Matrix2d::Identity()},
        Eigen::Vector2d(0.1, -0.2))));
  }
  expectAssemblyMatchesDense(p);
  for (int step = 0; step < 3; ++step) {  // new x, same structure: the constant part is reused
    p.value(3) += Eigen::Vector2d(0.4, -0.1);
    expectAssemblyMatchesDense(p);
  }
  EXPECT_EQ(p.patternBuilds(), 1u);
  EXPECT_TRUE(p.removeFactor(linear[2]));  // structure changes: the constant part must follow
  expectAssemblyMatchesDense(p);
  EXPECT_EQ(p.patternBuilds(), 1u);  // ... in the kept pattern
  EXPECT_EQ(p.patternReuses(), 1u);
  p.addFactor(std::make_shared<LinearFactor>(
      std::vector<Key>{0, 5},
      std::vector<Eigen::MatrixXd>{3.0 * Eigen::Matrix2d::Identity(), Eigen::Matrix2d::Identity()},
      Eigen::Vector2d(1.0, 0.0)));
  expectAssemblyMatchesDense(p);
  EXPECT_EQ(p.patternBuilds(), 2u);  // a block (0, 5) the pattern lacks: rebuilt
  p.addFactor(std::make_shared<LinearFactor>(
      std::vector<Key>{2, 3},
      std::vector<Eigen::MatrixXd>{Eigen::Matrix2d::Identity(), Eigen::Matrix2d::Identity()},
      Eigen::Vector2d(0.5, 0.5)));
  expectAssemblyMatchesDense(p);
  EXPECT_EQ(p.patternBuilds(), 2u);  // block (2, 3) exists: kept
  EXPECT_EQ(p.patternReuses(), 2u);
}

TEST(NormalEquations, EvaluateCostStopsOnceTheBoundIsExceeded) {
  Problem p(2);
  for (Key k = 0; k < 4; ++k) p.addVariable(k, Eigen::Vector2d(2.0 * k, 0.0));
  for (Key k = 0; k + 1 < 4; ++k) p.addFactor(std::make_shared<RangeFactor>(k, k + 1, 1.0, 1.0));
  NormalEquations& ne = p.normalEquations();
  const double full = ne.evaluateCost(p.values().data());
  EXPECT_GT(full, 0.0);
  EXPECT_EQ(ne.evaluateCost(p.values().data(), full), full);  // not exceeded: the full sum
  const double partial = ne.evaluateCost(p.values().data(), 0.1 * full);
  EXPECT_GT(partial, 0.1 * full);  // exceeded: a partial sum above the bound, at most the cost
  EXPECT_LT(partial, full);
}

// A trial linearisation leaves the current one alone until accepted, then equals linearize() at
// the trial point to the bit; an early-stopped or outdated trial cannot be accepted.
TEST(NormalEquations, TrialLinearizationIsSwappedInOnlyWhenComplete) {
  Problem p(2);
  for (Key k = 0; k < 4; ++k) p.addVariable(k, Eigen::Vector2d(2.0 * k, 0.3 * k));
  for (Key k = 0; k + 1 < 4; ++k) p.addFactor(std::make_shared<RangeFactor>(k, k + 1, 1.0, 1.0));
  p.addFactor(std::make_shared<RangeFactor>(0, 3, 2.5, 0.5));
  NormalEquations& ne = p.normalEquations();
  const Eigen::VectorXd x0 = p.values().data();
  Eigen::VectorXd x1 = x0;
  x1 += Eigen::VectorXd::LinSpaced(x1.size(), -0.4, 0.7);

  // Reference linearisation at x1.
  const double cost1 = ne.linearize(x1);
  const Eigen::MatrixXd H1(ne.matrix());
  const Eigen::VectorXd g1 = ne.gradient(), d1 = ne.hessianDiagonal();

  ne.linearize(x0);
  const Eigen::MatrixXd H0(ne.matrix());
  const Eigen::VectorXd g0 = ne.gradient();
  EXPECT_EQ(ne.linearizeTrial(x1), cost1);
  EXPECT_EQ(ne.linearizeTrial(x1), ne.evaluateCost(x1));
  // Not accepted yet: the current linearisation is still x0's.
  EXPECT_EQ(Eigen::MatrixXd(ne.matrix()), H0);
  EXPECT_EQ(ne.gradient(), g0);
  ne.acceptTrial();
  EXPECT_EQ(Eigen::MatrixXd(ne.matrix()), H1);
  EXPECT_EQ(ne.gradient(), g1);
  EXPECT_EQ(ne.hessianDiagonal(), d1);
  EXPECT_THROW(ne.acceptTrial(), std::logic_error);  // each trial is accepted once

  // Damping set on the current linearisation is not carried into an accepted trial.
  ne.setDamping(Eigen::VectorXd::Constant(x0.size(), 5.0));
  ne.linearizeTrial(x1);
  ne.acceptTrial();
  EXPECT_EQ(Eigen::MatrixXd(ne.matrix()), H1);

  // Stopped early: partial cost above the bound, not acceptable, current untouched.
  ne.linearize(x0);
  const double partial = ne.linearizeTrial(x1, 0.1 * cost1);
  EXPECT_GT(partial, 0.1 * cost1);
  EXPECT_LE(partial, cost1);
  EXPECT_THROW(ne.acceptTrial(), std::logic_error);
  EXPECT_EQ(Eigen::MatrixXd(ne.matrix()), H0);

  // A structural change between trial and acceptance invalidates the trial.
  ne.linearizeTrial(x1);
  p.addFactor(std::make_shared<RangeFactor>(1, 3, 1.0, 1.0));
  EXPECT_THROW(ne.acceptTrial(), std::logic_error);
  // A plain linearize() in between does too.
  ne.linearizeTrial(p.values().data());
  ne.linearize(p.values().data());
  EXPECT_THROW(ne.acceptTrial(), std::logic_error);
}

}  // namespace
