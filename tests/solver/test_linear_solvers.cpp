#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <limits>
#include <random>
#include <utility>

#include "posh/solver/BlockCholeskySolver.h"
#include "posh/solver/LinearSolver.h"

namespace {

using namespace posh::solver;

// Upper triangle of a random SPD block-tridiagonal matrix with an extra "root" block coupled to
// every block (the shape of a multi-chain graph).
Eigen::SparseMatrix<double> randomSpdUpper(int blocks, int n, unsigned seed, bool root = true) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  const int dim = blocks * n;
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(3 * dim, dim);
  for (int b = 0; b < blocks; ++b) {
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c) {
        J(b * n + r, b * n + c) = g(rng) + (r == c ? 3.0 : 0.0);
        if (b + 1 < blocks) J(dim + b * n + r, (b + 1) * n + c) = g(rng);
        if (b + 1 < blocks) J(dim + b * n + r, b * n + c) = g(rng);
        if (root && b > 0) J(2 * dim + b * n + r, c) = 0.1 * g(rng);
      }
  }
  const Eigen::MatrixXd H = J.transpose() * J;
  const Eigen::SparseMatrix<double> full = H.sparseView();
  return full.triangularView<Eigen::Upper>();
}

TEST(LinearSolver, FactoryKnowsEveryNameAndRejectsOthers) {
  for (const auto& name : linearSolverNames()) EXPECT_EQ(makeLinearSolver(name)->name(), name);
  EXPECT_THROW(makeLinearSolver("qr"), std::invalid_argument);
  const auto names = linearSolverNames();
  EXPECT_NE(std::find(names.begin(), names.end(), defaultLinearSolverName()), names.end());
}

TEST(LinearSolver, BackEndsMatchDenseSolveAndReuseAnalysis) {
  const Eigen::SparseMatrix<double> A = randomSpdUpper(30, 4, 5);
  const Eigen::MatrixXd dense = Eigen::MatrixXd(A).selfadjointView<Eigen::Upper>();
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(A.rows(), -1.0, 2.0);
  const Eigen::VectorXd ref = dense.llt().solve(b);
  for (const auto& name : linearSolverNames()) {
    auto s = makeLinearSolver(name);
    s->analyzePattern(A, 4);
    Eigen::VectorXd x;
    ASSERT_TRUE(s->factorize(A)) << name;
    ASSERT_TRUE(s->solve(b, x)) << name;
    EXPECT_LT((x - ref).cwiseAbs().maxCoeff(), 1e-10) << name;
    // New values, same pattern: numeric factorisation only.
    Eigen::SparseMatrix<double> A2 = A;
    for (int i = 0; i < A2.outerSize(); ++i) A2.coeffRef(i, i) += 1.0;
    const Eigen::MatrixXd dense2 = Eigen::MatrixXd(A2).selfadjointView<Eigen::Upper>();
    ASSERT_TRUE(s->factorize(A2)) << name;
    ASSERT_TRUE(s->solve(b, x)) << name;
    EXPECT_LT((x - dense2.llt().solve(b)).cwiseAbs().maxCoeff(), 1e-10) << name;
  }
}

TEST(LinearSolver, IndefiniteMatrixFailsCleanly) {
  Eigen::SparseMatrix<double> A = randomSpdUpper(5, 4, 9);
  for (const auto& name : linearSolverNames()) {
    auto s = makeLinearSolver(name);
    s->analyzePattern(A, 4);
    Eigen::SparseMatrix<double> bad = A;
    bad.coeffRef(7, 7) = -50.0;
    EXPECT_FALSE(s->factorize(bad)) << name;
    Eigen::VectorXd x;
    EXPECT_FALSE(s->solve(Eigen::VectorXd::Ones(A.rows()), x)) << name;
    Eigen::SparseMatrix<double> nan = A;
    nan.coeffRef(3, 3) = std::nan("");
    EXPECT_FALSE(s->factorize(nan)) << name;
    EXPECT_TRUE(s->factorize(A)) << name;  // recovers
    EXPECT_TRUE(s->solve(Eigen::VectorXd::Ones(A.rows()), x)) << name;
  }
}

TEST(BlockCholesky, EveryBlockSizeMatchesDenseSolve) {
  for (const int n : {1, 2, 3, 4, 6}) {  // 2, 4, 6 use the fixed-size kernels
    const Eigen::SparseMatrix<double> A = randomSpdUpper(12, n, 21 + static_cast<unsigned>(n));
    const Eigen::MatrixXd dense = Eigen::MatrixXd(A).selfadjointView<Eigen::Upper>();
    const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(A.rows(), 1.0, -3.0);
    BlockCholeskySolver s;
    s.analyzePattern(A, n);
    Eigen::VectorXd x;
    ASSERT_TRUE(s.factorize(A)) << n;
    ASSERT_TRUE(s.solve(b, x)) << n;
    EXPECT_LT((x - dense.llt().solve(b)).cwiseAbs().maxCoeff(), 1e-10) << n;
    // A scalar view of the same matrix (block_dim 1) gives the same answer.
    BlockCholeskySolver scalar;
    scalar.analyzePattern(A, 1);
    Eigen::VectorXd y;
    ASSERT_TRUE(scalar.factorize(A));
    ASSERT_TRUE(scalar.solve(b, y));
    EXPECT_LT((x - y).cwiseAbs().maxCoeff(), 1e-10) << n;
  }
}

TEST(BlockCholesky, Avx2AndPortableKernelsAgree) {
  // The 4 x 4 kernels pick AVX2 + FMA at run time; both paths must solve the same system (to
  // rounding: a fused multiply-add rounds once), with the forced-portable one as reference.
  const Eigen::SparseMatrix<double> A = randomSpdUpper(50, 4, 17);
  const Eigen::MatrixXd dense = Eigen::MatrixXd(A).selfadjointView<Eigen::Upper>();
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(A.rows(), -2.0, 1.0);
  BlockCholeskySolver fast, portable;
  portable.setUseAvx2(false);
  EXPECT_FALSE(portable.usesAvx2());
  Eigen::VectorXd x, y;
  for (BlockCholeskySolver* s : {&fast, &portable}) s->analyzePattern(A, 4);
  ASSERT_TRUE(fast.factorize(A));
  ASSERT_TRUE(portable.factorize(A));
  ASSERT_TRUE(fast.solve(b, x));
  ASSERT_TRUE(portable.solve(b, y));
  EXPECT_LT((x - y).cwiseAbs().maxCoeff(), 1e-12 * y.cwiseAbs().maxCoeff());
  EXPECT_LT((x - dense.llt().solve(b)).cwiseAbs().maxCoeff(), 1e-10);
  if (!fast.usesAvx2()) GTEST_SKIP() << "this CPU has no AVX2 + FMA: only the portable path ran";
}

TEST(BlockCholesky, ChainHasNoFillAndSharedRootLittle) {
  BlockCholeskySolver s;
  s.analyzePattern(randomSpdUpper(40, 4, 3, false), 4);
  EXPECT_EQ(s.factorBlocks(), 2u * 40u - 1u);  // block tridiagonal: L has the same pattern
  // A root block coupled to every block: AMD eliminates it last, so it adds one block per
  // column instead of filling the whole matrix (natural order with the root first would).
  s.analyzePattern(randomSpdUpper(40, 4, 3, true), 4);
  EXPECT_LE(s.factorBlocks(), 3u * 40u);
}

TEST(BlockCholesky, NonFiniteOffDiagonalEntriesFailTheFactorisation) {
  // The back-end has no finiteness pre-check: an off-diagonal NaN or infinity must still reach
  // a pivot through the updates and fail there.
  const Eigen::SparseMatrix<double> A = randomSpdUpper(8, 4, 13);
  for (const double bad : {std::nan(""), std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity()}) {
    for (const auto& [r, c] : {std::pair<int, int>{1, 6}, {29, 31}, {0, 31}, {2, 3}}) {
      Eigen::SparseMatrix<double> B = A;
      B.coeffRef(r, c) = bad;  // upper triangle (r < c); (29, 31) is in the last block
      for (const bool avx2 : {true, false}) {
        BlockCholeskySolver s;
        s.setUseAvx2(avx2);
        s.analyzePattern(B, 4);
        EXPECT_FALSE(s.factorize(B)) << bad << " at " << r << "," << c << " avx2 " << avx2;
        Eigen::VectorXd x;
        EXPECT_FALSE(s.solve(Eigen::VectorXd::Ones(B.rows()), x));
      }
    }
  }
}

TEST(BlockCholesky, RejectsABlockSizeThatDoesNotDivideTheMatrix) {
  const Eigen::SparseMatrix<double> A = randomSpdUpper(5, 4, 1);
  BlockCholeskySolver s;
  EXPECT_THROW(s.analyzePattern(A, 3), std::invalid_argument);
  EXPECT_THROW(s.analyzePattern(A, 0), std::invalid_argument);
  Eigen::VectorXd x;
  EXPECT_FALSE(s.solve(Eigen::VectorXd::Ones(A.rows()), x));  // nothing factorised
  s.analyzePattern(A, 4);
  EXPECT_THROW(s.factorize(randomSpdUpper(6, 4, 1)), std::logic_error);  // another pattern
}

}  // namespace
