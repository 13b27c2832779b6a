#pragma once
/// @file
/// Keeps a support state inside the workspace box: a hinge per face,
///   e = max(0, (lower + margin) - p_k) / sigma   and   max(0, p_k - (upper - margin)) / sigma,
/// with margin = robot radius + safety distance. Not in GPMP2 (its datasets wall the workspace
/// in), but without it an obstacle pushing a chain can push it out of the world.

#include <Eigen/Core>

#include "posh/solver/Factor.h"

namespace posh::factors {

template <int D>
class WorkspaceBoundsFactor final : public solver::Factor {
 public:
  /// @param lower, upper workspace box [m] (first D entries used). @param margin [m] >= 0.
  /// @param sigma [m] > 0, weight 1 / sigma^2 (the obstacle sigma is the natural choice).
  WorkspaceBoundsFactor(solver::Key key, const Eigen::Vector3d& lower, const Eigen::Vector3d& upper,
                        double margin, double sigma)
      : solver::Factor({key}, D),
        lower_(lower.head<D>().array() + margin),
        upper_(upper.head<D>().array() - margin),
        inv_sigma_(1.0 / sigma) {}

  int evaluate(const double* const* x, int block_dim, double* error,
               double* const* jacobians) const override {
    const solver::ConstVectorMap<D> p(x[0]);
    int rows = 0;
    for (int k = 0; k < D; ++k) {
      double e = 0.0, sign = 0.0;
      if (p[k] < lower_[k]) {
        e = (lower_[k] - p[k]) * inv_sigma_;
        sign = -1.0;
      } else if (p[k] > upper_[k]) {
        e = (p[k] - upper_[k]) * inv_sigma_;
        sign = 1.0;
      } else {
        continue;  // inside: no row, as an inactive hinge
      }
      error[rows] = e;
      if (jacobians) {
        double* row = jacobians[0] + rows * block_dim;
        for (int c = 0; c < block_dim; ++c) row[c] = 0.0;
        row[k] = sign * inv_sigma_;
      }
      ++rows;
    }
    return rows;
  }

 private:
  Eigen::Matrix<double, D, 1> lower_, upper_;
  double inv_sigma_;
};

}  // namespace posh::factors
