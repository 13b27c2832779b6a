// SpeedLimitFactor: the hinge against the analytic speed excess, and its Jacobian against
// central finite differences, in 2D and 3D.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <random>

#include "posh/factors/SpeedLimitFactor.h"

namespace {

template <int D>
int evaluate(const posh::factors::SpeedLimitFactor<D>& f, const Eigen::VectorXd& x, double& error,
             Eigen::VectorXd* jacobian) {
  const double* xp[1] = {x.data()};
  Eigen::VectorXd row(2 * D);
  double* jp[1] = {row.data()};
  error = 0.0;
  const int rows = f.evaluate(xp, 2 * D, &error, jacobian ? jp : nullptr);
  if (jacobian) *jacobian = row;
  return rows;
}

template <int D>
void checkDimension() {
  const double max_speed = 2.0, sigma = 0.2;  // [m/s]
  const posh::factors::SpeedLimitFactor<D> f(0, max_speed, sigma);
  std::mt19937 rng(7 + D);
  std::normal_distribution<double> g(0.0, 2.0);
  int active = 0;
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::VectorXd x(2 * D);
    for (int k = 0; k < 2 * D; ++k) x[k] = g(rng);
    const double speed = x.tail(D).norm();
    double e = 0.0;
    Eigen::VectorXd J;
    const int rows = evaluate(f, x, e, &J);
    if (speed <= max_speed) {
      EXPECT_EQ(rows, 0) << "speed " << speed;
      continue;
    }
    ++active;
    ASSERT_EQ(rows, 1);
    EXPECT_NEAR(e, (speed - max_speed) / sigma, 1e-12);
    const double h = 1e-6;
    for (int c = 0; c < 2 * D; ++c) {
      Eigen::VectorXd xp = x, xm = x;
      xp[c] += h;
      xm[c] -= h;
      double ep = 0.0, em = 0.0;
      evaluate(f, xp, ep, nullptr);
      evaluate(f, xm, em, nullptr);
      EXPECT_NEAR(J[c], (ep - em) / (2 * h), 1e-6) << "component " << c;
    }
  }
  EXPECT_GT(active, 10);  // both branches were exercised
}

}  // namespace

TEST(SpeedLimitFactor, HingeAndJacobianMatchFiniteDifferences2D) {
  checkDimension<2>();
}

TEST(SpeedLimitFactor, HingeAndJacobianMatchFiniteDifferences3D) {
  checkDimension<3>();
}
