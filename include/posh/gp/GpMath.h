#pragma once
/// @file
/// Constant-velocity Gaussian-process prior (white noise on acceleration), docs/design.md §3.
///
/// A support state is x = [p; v] in R^{2D} for workspace dimension D (2 or 3). Everything here is
/// fixed-size Eigen, header-only, allocation-free, and pure (thread-safe). Times are in seconds,
/// positions in metres, velocities in m/s; Qc is the power-spectral density of the acceleration
/// noise [m^2 s^-3] (default identity).

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace posh::gp {

/// Support state [p; v], 2D entries.
template <int D>
using State = Eigen::Matrix<double, 2 * D, 1>;
/// A 2D x 2D matrix acting on states (Phi, Q, Lambda, Psi, ...).
template <int D>
using StateMatrix = Eigen::Matrix<double, 2 * D, 2 * D>;
/// A D x D matrix (Qc and its blocks).
template <int D>
using SpaceMatrix = Eigen::Matrix<double, D, D>;

/// State transition of the constant-velocity model over tau [s]: [[I, tau I], [0, I]].
template <int D>
StateMatrix<D> Phi(double tau) {
  StateMatrix<D> phi = StateMatrix<D>::Identity();
  phi.template topRightCorner<D, D>().diagonal().setConstant(tau);
  return phi;
}

/// Process-noise covariance accumulated over tau [s] > 0 for acceleration PSD Qc:
/// [[tau^3/3 Qc, tau^2/2 Qc], [tau^2/2 Qc, tau Qc]].
template <int D>
StateMatrix<D> Q(double tau, const SpaceMatrix<D>& Qc = SpaceMatrix<D>::Identity()) {
  StateMatrix<D> q;
  q.template topLeftCorner<D, D>() = tau * tau * tau / 3.0 * Qc;
  q.template topRightCorner<D, D>() = tau * tau / 2.0 * Qc;
  q.template bottomLeftCorner<D, D>() = tau * tau / 2.0 * Qc;
  q.template bottomRightCorner<D, D>() = tau * Qc;
  return q;
}

/// Closed-form inverse of Q(tau, Qc), tau > 0, Qc symmetric positive definite:
/// [[12/tau^3 Qc^-1, -6/tau^2 Qc^-1], [-6/tau^2 Qc^-1, 4/tau Qc^-1]].
template <int D>
StateMatrix<D> Qinv(double tau, const SpaceMatrix<D>& Qc = SpaceMatrix<D>::Identity()) {
  // Qc is D x D, D <= 3: a fixed-size LLT is the stable way to invert it.
  const SpaceMatrix<D> qcInv = Qc.llt().solve(SpaceMatrix<D>::Identity());
  StateMatrix<D> qi;
  qi.template topLeftCorner<D, D>() = 12.0 / (tau * tau * tau) * qcInv;
  qi.template topRightCorner<D, D>() = -6.0 / (tau * tau) * qcInv;
  qi.template bottomLeftCorner<D, D>() = -6.0 / (tau * tau) * qcInv;
  qi.template bottomRightCorner<D, D>() = 4.0 / tau * qcInv;
  return qi;
}

/// Interpolation gain on the later state x_j at time tau in (0, dt) after x_i:
/// Psi = Q(tau) Phi(dt - tau)^T Q(dt)^-1. Qc cancels analytically; it is kept so the formula is
/// the general one of the GP posterior mean.
template <int D>
StateMatrix<D> Psi(double tau, double dt, const SpaceMatrix<D>& Qc = SpaceMatrix<D>::Identity()) {
  return Q<D>(tau, Qc) * Phi<D>(dt - tau).transpose() * Qinv<D>(dt, Qc);
}

/// Interpolation gain on the earlier state x_i: Lambda = Phi(tau) - Psi(tau) Phi(dt).
template <int D>
StateMatrix<D> LambdaFromPsi(const StateMatrix<D>& psi, double tau, double dt) {
  return Phi<D>(tau) - psi * Phi<D>(dt);
}
/// The same from tau and dt.
template <int D>
StateMatrix<D> Lambda(double tau, double dt,
                      const SpaceMatrix<D>& Qc = SpaceMatrix<D>::Identity()) {
  return LambdaFromPsi<D>(Psi<D>(tau, dt, Qc), tau, dt);
}

/// GP posterior mean at tau in [0, dt] between x_i (time 0) and x_j (time dt):
/// Lambda x_i + Psi x_j, a cubic Hermite curve per axis. tau = 0 and tau = dt return x_i and
/// x_j (up to rounding).
template <int D>
State<D> interpolate(const State<D>& x_i, const State<D>& x_j, double tau, double dt) {
  return Lambda<D>(tau, dt) * x_i + Psi<D>(tau, dt) * x_j;
}

/// Unwhitened GP prior error between consecutive states: Phi(dt) x_i - x_j. Zero for
/// constant-velocity motion.
template <int D>
State<D> priorError(const State<D>& x_i, const State<D>& x_j, double dt) {
  return Phi<D>(dt) * x_i - x_j;
}

/// Precomputed Lambda/Psi for one (tau, dt), for factors that interpolate at a fixed time many
/// times (e.g. interpolated obstacle factors). Immutable after construction; thread-safe.
template <int D>
class GpInterpolator {
 public:
  /// @param tau time after x_i [s], 0 <= tau <= dt. @param dt time between x_i and x_j [s] > 0.
  GpInterpolator(double tau, double dt) : tau_(tau), dt_(dt), psi_(Psi<D>(tau, dt)) {
    lambda_ = LambdaFromPsi<D>(psi_, tau, dt);  // Lambda() without computing Psi again
  }

  State<D> interpolate(const State<D>& x_i, const State<D>& x_j) const {
    return lambda_ * x_i + psi_ * x_j;
  }
  double tau() const { return tau_; }
  double dt() const { return dt_; }
  /// d x(tau) / d x_i.
  const StateMatrix<D>& lambda() const { return lambda_; }
  /// d x(tau) / d x_j.
  const StateMatrix<D>& psi() const { return psi_; }

 private:
  double tau_;
  double dt_;
  StateMatrix<D> lambda_;
  StateMatrix<D> psi_;
};

}  // namespace posh::gp
