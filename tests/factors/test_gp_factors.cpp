#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <memory>
#include <random>
#include <vector>

#include "posh/factors/GpPriorFactor.h"
#include "posh/factors/PriorFactor.h"
#include "posh/gp/GpMath.h"
#include "posh/solver/LevenbergMarquardt.h"
#include "posh/solver/Problem.h"

namespace {

using namespace posh;
using posh::factors::GpPriorFactor;
using posh::factors::PriorFactor;

// Analytic Jacobian blocks of `f` at x vs central finite differences of its error.
void expectJacobiansMatchFiniteDifferences(const solver::Factor& f,
                                           std::vector<Eigen::VectorXd> x) {
  const int n = static_cast<int>(x[0].size());
  const int nk = static_cast<int>(f.keys().size());
  auto evaluate = [&](std::vector<Eigen::VectorXd>& at, Eigen::VectorXd& e,
                      std::vector<Eigen::MatrixXd>* J) {
    std::vector<const double*> xp;
    for (auto& v : at) xp.push_back(v.data());
    std::vector<std::vector<double>> jb(nk, std::vector<double>(f.maxRows() * n));
    std::vector<double*> jp;
    for (auto& b : jb) jp.push_back(b.data());
    e.resize(f.maxRows());
    const int rows = f.evaluate(xp.data(), n, e.data(), J ? jp.data() : nullptr);
    e.conservativeResize(rows);
    if (J) {
      J->clear();
      for (auto& b : jb)
        J->push_back(
            Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
                b.data(), rows, n));
    }
  };
  Eigen::VectorXd e0;
  std::vector<Eigen::MatrixXd> J;
  evaluate(x, e0, &J);
  const double h = 1e-6;
  for (int k = 0; k < nk; ++k) {
    Eigen::MatrixXd numeric(e0.size(), n);
    for (int c = 0; c < n; ++c) {
      auto xp = x, xm = x;
      xp[k][c] += h;
      xm[k][c] -= h;
      Eigen::VectorXd ep, em;
      evaluate(xp, ep, nullptr);
      evaluate(xm, em, nullptr);
      numeric.col(c) = (ep - em) / (2 * h);
    }
    const double scale = 1.0 + J[k].cwiseAbs().maxCoeff();
    EXPECT_LT((numeric - J[k]).cwiseAbs().maxCoeff(), 1e-6 * scale) << "key " << k;
  }
}

template <typename T>
class GpFactorTest : public ::testing::Test {};
struct Dim2 {
  static constexpr int D = 2;
};
struct Dim3 {
  static constexpr int D = 3;
};
using Dims = ::testing::Types<Dim2, Dim3>;
TYPED_TEST_SUITE(GpFactorTest, Dims);

TYPED_TEST(GpFactorTest, GpPriorJacobiansAndWhitening) {
  constexpr int D = TypeParam::D;
  std::mt19937 rng(D);
  std::normal_distribution<double> g;
  gp::SpaceMatrix<D> A = gp::SpaceMatrix<D>::NullaryExpr([&] { return g(rng); });
  const gp::SpaceMatrix<D> Qc = A * A.transpose() + gp::SpaceMatrix<D>::Identity();
  for (double scale : {1.0, 0.25}) {
    const double dt = 0.5;
    const GpPriorFactor<D> f(1, 2, dt, Qc, scale);
    const gp::State<D> xi = gp::State<D>::NullaryExpr([&] { return g(rng); });
    const gp::State<D> xj = gp::State<D>::NullaryExpr([&] { return g(rng); });
    expectJacobiansMatchFiniteDifferences(f, {xi, xj});
    // Whitened cost equals 0.5 e^T Q(dt, scale Qc)^-1 e.
    gp::State<D> e;
    const double* xs[2] = {xi.data(), xj.data()};
    EXPECT_EQ(f.evaluate(xs, 2 * D, e.data(), nullptr), 2 * D);
    const gp::State<D> raw = gp::Phi<D>(dt) * xi - xj;
    EXPECT_NEAR(e.squaredNorm(), raw.dot(gp::Qinv<D>(dt, scale * Qc) * raw),
                1e-9 * e.squaredNorm());
    EXPECT_LT((f.unwhitenedError(xi, xj) - raw).norm(), 1e-14);
  }
  EXPECT_THROW(GpPriorFactor<D>(1, 2, 0.0), std::invalid_argument);
  EXPECT_THROW(GpPriorFactor<D>(1, 2, 0.5, Qc, -1.0), std::invalid_argument);
}

// A prior copied from another one with the same noise is that prior on other keys: the same
// errors and Jacobians to the bit.
TYPED_TEST(GpFactorTest, GpPriorFromAPrototypeEqualsAFreshOne) {
  constexpr int D = TypeParam::D;
  std::mt19937 rng(10 + D);
  std::normal_distribution<double> g;
  const gp::SpaceMatrix<D> Qc = 2.5 * gp::SpaceMatrix<D>::Identity();
  const GpPriorFactor<D> prototype(0, 1, 0.4, Qc, 100.0);
  const GpPriorFactor<D> copy(5, 9, prototype);
  const GpPriorFactor<D> fresh(5, 9, 0.4, Qc, 100.0);
  EXPECT_EQ(copy.keys(), fresh.keys());
  EXPECT_EQ(copy.dt(), fresh.dt());
  const gp::State<D> xi = gp::State<D>::NullaryExpr([&] { return g(rng); });
  const gp::State<D> xj = gp::State<D>::NullaryExpr([&] { return g(rng); });
  const double* xs[2] = {xi.data(), xj.data()};
  gp::State<D> e_copy, e_fresh;
  gp::StateMatrix<D> jc[2], jf[2];
  double* js_copy[2] = {jc[0].data(), jc[1].data()};
  double* js_fresh[2] = {jf[0].data(), jf[1].data()};
  ASSERT_EQ(copy.evaluate(xs, 2 * D, e_copy.data(), js_copy), 2 * D);
  ASSERT_EQ(fresh.evaluate(xs, 2 * D, e_fresh.data(), js_fresh), 2 * D);
  EXPECT_EQ(e_copy, e_fresh);
  EXPECT_EQ(jc[0], jf[0]);
  EXPECT_EQ(jc[1], jf[1]);
}

TYPED_TEST(GpFactorTest, PriorJacobianAndError) {
  constexpr int D = TypeParam::D;
  Eigen::VectorXd m = Eigen::VectorXd::LinSpaced(2 * D, 1.0, 2.0);
  Eigen::VectorXd sig = Eigen::VectorXd::LinSpaced(2 * D, 0.1, 0.5);
  const PriorFactor f(7, m, sig);
  const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(2 * D, -1.0, 3.0);
  expectJacobiansMatchFiniteDifferences(f, {x});
  Eigen::VectorXd e(2 * D);
  const double* xs[1] = {x.data()};
  f.evaluate(xs, 2 * D, e.data(), nullptr);
  EXPECT_LT((e - (x - m).cwiseQuotient(sig)).norm(), 1e-14);
  EXPECT_THROW(PriorFactor(7, m, 0.0), std::invalid_argument);
  EXPECT_THROW(PriorFactor(7, m, Eigen::VectorXd::Ones(3)), std::invalid_argument);
}

// Start prior, goal prior, GP priors, no obstacles, badly initialised: LM must find the GP
// posterior mean. With consistent endpoint velocities that is the straight constant-velocity
// line; from rest to rest it is the cubic Hermite curve between the end states, i.e. the GP
// interpolation over the whole horizon.
template <int D>
void solveChain(const gp::State<D>& start, const gp::State<D>& goal, int intervals, double dt,
                const std::string& back_end) {
  solver::Problem p(2 * D);
  std::mt19937 rng(1);
  std::normal_distribution<double> g;
  for (int k = 0; k <= intervals; ++k)
    p.addVariable(k, gp::State<D>::NullaryExpr([&] { return 3.0 * g(rng); }));
  p.addFactor(std::make_shared<PriorFactor>(0, start, 1e-4));
  p.addFactor(std::make_shared<PriorFactor>(intervals, goal, 1e-4));
  for (int k = 0; k < intervals; ++k) p.addFactor(std::make_shared<GpPriorFactor<D>>(k, k + 1, dt));
  solver::LevenbergMarquardtOptions o;
  o.linear_solver = back_end;
  o.relative_tolerance = 1e-10;
  solver::LevenbergMarquardt lm(o);
  const auto s = lm.optimize(p);
  EXPECT_TRUE(s.converged()) << s.report();
  for (std::size_t i = 1; i < s.cost_history.size(); ++i)
    EXPECT_LE(s.cost_history[i], s.cost_history[i - 1]);
  const double T = intervals * dt;
  for (int k = 0; k <= intervals; ++k) {
    const gp::State<D> expected = gp::interpolate<D>(start, goal, k * dt, T);
    EXPECT_LT((p.value(k) - expected).cwiseAbs().maxCoeff(), 1e-5) << "state " << k;
  }
}

TYPED_TEST(GpFactorTest, ChainOptimumIsConstantVelocityLine) {
  constexpr int D = TypeParam::D;
  const int intervals = 20;
  const double dt = 0.5;
  gp::State<D> start, goal;
  start.template head<D>().setConstant(1.0);
  start.template tail<D>() = Eigen::Matrix<double, D, 1>::LinSpaced(0.8, -0.4);
  goal = gp::Phi<D>(intervals * dt) * start;
  for (const auto& name : solver::linearSolverNames()) {
    SCOPED_TRACE(name);
    solveChain<D>(start, goal, intervals, dt, name);
  }
  // Sanity of the expectation itself: the constant-velocity line.
  EXPECT_LT((gp::interpolate<D>(start, goal, 3.0, intervals * dt) - gp::Phi<D>(3.0) * start)
                .cwiseAbs()
                .maxCoeff(),
            1e-9);
}

TYPED_TEST(GpFactorTest, ChainOptimumRestToRestIsCubicOnTheSegment) {
  constexpr int D = TypeParam::D;
  gp::State<D> start = gp::State<D>::Zero(), goal = gp::State<D>::Zero();
  goal.template head<D>() = Eigen::Matrix<double, D, 1>::LinSpaced(4.0, 8.0);
  solveChain<D>(start, goal, 12, 0.5, solver::defaultLinearSolverName());
}

}  // namespace
