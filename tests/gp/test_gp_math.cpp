#include <gtest/gtest.h>

#include "posh/gp/GpMath.h"

namespace {

using namespace posh::gp;

template <int D>
SpaceMatrix<D> someQc() {
  // A non-diagonal SPD PSD so that the Qc-dependent formulas are really exercised.
  SpaceMatrix<D> a = SpaceMatrix<D>::Identity();
  a(0, D - 1) = 0.3;
  return a * a.transpose() + 0.5 * SpaceMatrix<D>::Identity();
}

template <typename T>
class GpMathTest : public ::testing::Test {};
struct Dim2 {
  static constexpr int D = 2;
};
struct Dim3 {
  static constexpr int D = 3;
};
using Dims = ::testing::Types<Dim2, Dim3>;
TYPED_TEST_SUITE(GpMathTest, Dims);

TEST(GpMath, DesignTestVector) {
  // docs/design.md §3: dt 0.1, tau 0.03, p_i 0, v_i 10, p_j 1, v_j 10 -> p(tau) = 0.3.
  State<2> xi, xj;
  xi << 0, 0, 10, 10;
  xj << 1, 1, 10, 10;
  const State<2> x = interpolate<2>(xi, xj, 0.03, 0.1);
  EXPECT_NEAR(x[0], 0.3, 1e-12);
  EXPECT_NEAR(x[1], 0.3, 1e-12);
  EXPECT_NEAR(x[2], 10.0, 1e-10);
}

TYPED_TEST(GpMathTest, PhiComposesOverTime) {
  constexpr int D = TypeParam::D;
  EXPECT_TRUE((Phi<D>(0.2) * Phi<D>(0.3)).isApprox(Phi<D>(0.5), 1e-14));
}

TYPED_TEST(GpMathTest, QTimesQinvIsIdentity) {
  constexpr int D = TypeParam::D;
  for (double tau : {0.01, 0.1, 0.5, 2.0}) {
    const StateMatrix<D> prod = Q<D>(tau, someQc<D>()) * Qinv<D>(tau, someQc<D>());
    EXPECT_LT((prod - StateMatrix<D>::Identity()).cwiseAbs().maxCoeff(), 1e-9) << "tau " << tau;
  }
}

TYPED_TEST(GpMathTest, QMatchesNumericalIntegral) {
  // Q(tau) = int_0^tau Phi(s) B Qc B^T Phi(s)^T ds with B = [0; I]. Simpson's rule is exact for
  // the (at most quadratic in s) integrand.
  constexpr int D = TypeParam::D;
  const double tau = 0.7;
  const SpaceMatrix<D> qc = someQc<D>();
  Eigen::Matrix<double, 2 * D, D> B = Eigen::Matrix<double, 2 * D, D>::Zero();
  B.template bottomRows<D>().setIdentity();
  auto integrand = [&](double s) -> StateMatrix<D> {
    return Phi<D>(s) * B * qc * B.transpose() * Phi<D>(s).transpose();
  };
  const int n = 64;  // even number of Simpson intervals
  const double h = tau / n;
  StateMatrix<D> sum = integrand(0.0) + integrand(tau);
  for (int k = 1; k < n; ++k) sum += (k % 2 ? 4.0 : 2.0) * integrand(k * h);
  const StateMatrix<D> numeric = sum * h / 3.0;
  EXPECT_LT((numeric - Q<D>(tau, qc)).cwiseAbs().maxCoeff(), 1e-12);
}

TYPED_TEST(GpMathTest, InterpolationReproducesEndpoints) {
  constexpr int D = TypeParam::D;
  const State<D> xi = State<D>::LinSpaced(-1.0, 2.0);
  const State<D> xj = State<D>::LinSpaced(3.0, 0.5);
  const double dt = 0.5;
  EXPECT_LT((interpolate<D>(xi, xj, 0.0, dt) - xi).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((interpolate<D>(xi, xj, dt, dt) - xj).cwiseAbs().maxCoeff(), 1e-12);
}

TYPED_TEST(GpMathTest, ConstantVelocityHasZeroPriorErrorAndInterpolatesOnTheLine) {
  constexpr int D = TypeParam::D;
  const double dt = 0.5;
  State<D> xi;
  xi.template head<D>().setConstant(1.0);
  xi.template tail<D>() = Eigen::Matrix<double, D, 1>::LinSpaced(0.5, -2.0);
  const State<D> xj = Phi<D>(dt) * xi;
  EXPECT_LT(priorError<D>(xi, xj, dt).norm(), 1e-15);
  const State<D> mid = interpolate<D>(xi, xj, 0.2, dt);
  EXPECT_LT((mid - Phi<D>(0.2) * xi).cwiseAbs().maxCoeff(), 1e-12);
}

TYPED_TEST(GpMathTest, LambdaPsiMatchCubicHermite) {
  // Independent computation: per axis, p(tau) is the cubic Hermite curve through (p_i, v_i) at 0
  // and (p_j, v_j) at dt; v(tau) is its derivative. Qc must cancel.
  constexpr int D = TypeParam::D;
  const double dt = 0.4;
  for (double tau : {0.05, 0.13, 0.2, 0.37}) {
    const double s = tau / dt;
    const double h00 = 2 * s * s * s - 3 * s * s + 1, h10 = s * s * s - 2 * s * s + s;
    const double h01 = -2 * s * s * s + 3 * s * s, h11 = s * s * s - s * s;
    // Derivatives with respect to tau.
    const double d00 = (6 * s * s - 6 * s) / dt, d10 = 3 * s * s - 4 * s + 1;
    const double d01 = (-6 * s * s + 6 * s) / dt, d11 = 3 * s * s - 2 * s;
    StateMatrix<D> lambda = StateMatrix<D>::Zero(), psi = StateMatrix<D>::Zero();
    const auto I = SpaceMatrix<D>::Identity();
    lambda.template topLeftCorner<D, D>() = h00 * I;
    lambda.template topRightCorner<D, D>() = h10 * dt * I;
    lambda.template bottomLeftCorner<D, D>() = d00 * I;
    lambda.template bottomRightCorner<D, D>() = d10 * I;
    psi.template topLeftCorner<D, D>() = h01 * I;
    psi.template topRightCorner<D, D>() = h11 * dt * I;
    psi.template bottomLeftCorner<D, D>() = d01 * I;
    psi.template bottomRightCorner<D, D>() = d11 * I;
    EXPECT_LT((Lambda<D>(tau, dt, someQc<D>()) - lambda).cwiseAbs().maxCoeff(), 1e-10);
    EXPECT_LT((Psi<D>(tau, dt, someQc<D>()) - psi).cwiseAbs().maxCoeff(), 1e-10);
    const GpInterpolator<D> interp(tau, dt);
    EXPECT_LT((interp.lambda() - lambda).cwiseAbs().maxCoeff(), 1e-10);
    EXPECT_LT((interp.psi() - psi).cwiseAbs().maxCoeff(), 1e-10);
  }
}

}  // namespace
