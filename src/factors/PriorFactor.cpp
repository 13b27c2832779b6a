#include "posh/factors/PriorFactor.h"

#include <stdexcept>
#include <string>

namespace posh::factors {

PriorFactor::PriorFactor(solver::Key key, const Eigen::VectorXd& measured,
                         const Eigen::VectorXd& sigmas)
    : solver::Factor({key}, static_cast<int>(measured.size())),
      measured_(measured),
      sigmas_(sigmas) {
  if (sigmas.size() != measured.size())
    throw std::invalid_argument("PriorFactor: sigmas and measured differ in size");
  if (!((sigmas.array() > 0.0).all()))
    throw std::invalid_argument("PriorFactor: every sigma must be > 0");
  inv_sigmas_ = sigmas_.cwiseInverse();
}

PriorFactor::PriorFactor(solver::Key key, const Eigen::VectorXd& measured, double sigma)
    : PriorFactor(key, measured, Eigen::VectorXd::Constant(measured.size(), sigma)) {}

int PriorFactor::evaluate(const double* const* x, int block_dim, double* error,
                          double* const* jacobians) const {
  const int n = static_cast<int>(measured_.size());
  if (block_dim != n)
    throw std::invalid_argument("PriorFactor: block size " + std::to_string(block_dim) +
                                ", expected " + std::to_string(n));
  Eigen::Map<Eigen::VectorXd>(error, n) =
      (Eigen::Map<const Eigen::VectorXd>(x[0], n) - measured_).cwiseProduct(inv_sigmas_);
  if (jacobians) {
    Eigen::Map<Eigen::MatrixXd> J(jacobians[0], n, n);  // square: row/column-major alike
    J.setZero();
    J.diagonal() = inv_sigmas_;
  }
  return n;
}

}  // namespace posh::factors
