#pragma once
/// @file
/// Unary prior pinning one variable block to a measured value.

#include <Eigen/Core>

#include "posh/solver/Factor.h"

namespace posh::factors {

/// Error e_i = (x_i - measured_i) / sigma_i per component, Jacobian diag(1 / sigma). Used for
/// the start prior (x_0 = measured state) and the goal prior (p = goal, v = 0), both with
/// sigma 1e-4 in docs/design.md §3. Works for any block size. Immutable; thread-safe.
class PriorFactor final : public solver::Factor {
 public:
  /// @param sigmas standard deviation per component (same size as measured, all > 0), in the
  /// units of the variable. @throws std::invalid_argument on size mismatch or sigma <= 0.
  PriorFactor(solver::Key key, const Eigen::VectorXd& measured, const Eigen::VectorXd& sigmas);
  /// Same sigma for every component.
  PriorFactor(solver::Key key, const Eigen::VectorXd& measured, double sigma);

  int evaluate(const double* const* x, int block_dim, double* error,
               double* const* jacobians) const override;
  /// Linear error: the Jacobians are constant.
  bool constantJacobian() const override { return true; }

  const Eigen::VectorXd& measured() const { return measured_; }
  const Eigen::VectorXd& sigmas() const { return sigmas_; }

 private:
  Eigen::VectorXd measured_;
  Eigen::VectorXd sigmas_;
  Eigen::VectorXd inv_sigmas_;
};

}  // namespace posh::factors
