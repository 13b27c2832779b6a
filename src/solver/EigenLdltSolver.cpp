#include "posh/solver/EigenLdltSolver.h"

namespace posh::solver {

void EigenLdltSolver::analyzePattern(const Eigen::SparseMatrix<double>& upper, int /*block_dim*/) {
  ldlt_.analyzePattern(upper);
  factorized_ = false;
}

bool EigenLdltSolver::factorize(const Eigen::SparseMatrix<double>& upper) {
  factorized_ = false;
  if (!Eigen::Map<const Eigen::VectorXd>(upper.valuePtr(), upper.nonZeros()).allFinite())
    return false;
  ldlt_.factorize(upper);
  factorized_ = ldlt_.info() == Eigen::Success;
  if (factorized_) {
    const auto& d = ldlt_.vectorD();
    // (d > 0) is false for NaN, so this also rejects non-finite pivots.
    factorized_ = (d.array() > 0.0).all() && d.allFinite();
  }
  return factorized_;
}

bool EigenLdltSolver::solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) {
  if (!factorized_) return false;
  x = ldlt_.solve(b);
  return ldlt_.info() == Eigen::Success && x.allFinite();
}

}  // namespace posh::solver
