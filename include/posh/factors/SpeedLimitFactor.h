#pragma once
/// @file
/// Keeps a support state's speed within the robot's: one hinge on the velocity part of [p; v],
///   e = max(0, |v| - max_speed) / sigma,   de/dv = v^T / (|v| sigma) when active.
/// GPMP2 has the same kind of hinge on joint velocities. Without it the GP prior, which only
/// minimises acceleration, happily plans a start from rest that peaks above what the robot can
/// do; the graph then finds every path infeasible (TrajectoryGraph::withinSpeed).

#include <Eigen/Core>

#include "posh/solver/Factor.h"

namespace posh::factors {

template <int D>
class SpeedLimitFactor final : public solver::Factor {
 public:
  /// @param max_speed [m/s] > 0. @param sigma [m/s] > 0, weight 1 / sigma^2.
  SpeedLimitFactor(solver::Key key, double max_speed, double sigma)
      : solver::Factor({key}, 1), max_speed_(max_speed), inv_sigma_(1.0 / sigma) {}

  int evaluate(const double* const* x, int block_dim, double* error,
               double* const* jacobians) const override {
    const solver::ConstVectorMap<D> v(x[0] + D);
    const double speed = v.norm();
    if (!(speed > max_speed_)) return 0;  // within the limit: no row, as an inactive hinge
    error[0] = (speed - max_speed_) * inv_sigma_;
    if (jacobians) {
      double* row = jacobians[0];
      for (int c = 0; c < block_dim; ++c) row[c] = 0.0;
      for (int k = 0; k < D; ++k) row[D + k] = v[k] / speed * inv_sigma_;
    }
    return 1;
  }

 private:
  double max_speed_;
  double inv_sigma_;
};

}  // namespace posh::factors
