#pragma once
/// @file
/// Constant-velocity GP prior between two consecutive support states (docs/design.md §3).

#include <Eigen/Cholesky>
#include <memory>

#include "posh/gp/GpMath.h"
#include "posh/solver/Factor.h"

namespace posh::factors {

/// Error e = Phi(dt) x_i - x_j between x_i and the state x_j one interval dt later, whitened by
/// the upper Cholesky factor U of Q(dt, qc_scale * Qc)^-1 (U^T U = Q^-1), so its cost is
/// 0.5 e^T Q^-1 e. Jacobians: U Phi(dt) and -U. Interconnection edges between chains use the same
/// factor with qc_scale = Q_I. Variable blocks have size 2D. Immutable; thread-safe.
/// Factors with the same dt and noise share one copy of the matrices (see the second
/// constructor): the optimiser streams over every factor at every iteration, so less memory per
/// factor is less time waiting on loads.
template <int D>
class GpPriorFactor final : public solver::Factor {
 public:
  using State = gp::State<D>;
  using StateMatrix = gp::StateMatrix<D>;

  /// @param key_i earlier state, @param key_j later state, @param dt interval [s] > 0,
  /// @param Qc acceleration PSD (D x D, SPD), @param qc_scale multiplies Qc (> 0).
  /// @throws std::invalid_argument on dt <= 0 or qc_scale <= 0.
  GpPriorFactor(solver::Key key_i, solver::Key key_j, double dt,
                const gp::SpaceMatrix<D>& Qc = gp::SpaceMatrix<D>::Identity(),
                double qc_scale = 1.0);

  /// The same prior (dt and noise) as `same_noise` between two other states: shares its
  /// precomputed matrices, which depend only on dt and Qc (a graph's edges share a few).
  GpPriorFactor(solver::Key key_i, solver::Key key_j, const GpPriorFactor& same_noise);

  int evaluate(const double* const* x, int block_dim, double* error,
               double* const* jacobians) const override;
  /// Linear error: the Jacobians are constant.
  bool constantJacobian() const override { return true; }

  double dt() const { return model_->dt; }
  /// Unwhitened error Phi(dt) x_i - x_j.
  State unwhitenedError(const State& x_i, const State& x_j) const {
    return model_->phi * x_i - x_j;
  }
  /// U with U^T U = Q(dt)^-1.
  const StateMatrix& sqrtInformation() const { return model_->sqrt_info; }

 private:
  struct Model {
    double dt;
    StateMatrix phi;
    StateMatrix sqrt_info;
    StateMatrix whitened_phi;  // U Phi(dt): the Jacobian w.r.t. x_i, constant
  };
  std::shared_ptr<const Model> model_;  // never null
};

extern template class GpPriorFactor<2>;
extern template class GpPriorFactor<3>;

}  // namespace posh::factors
