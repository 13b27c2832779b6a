#pragma once
/// @file
/// CHOLMOD (SuiteSparse) Cholesky back-end through Eigen's CholmodSupport.

#include <memory>

#include "posh/solver/LinearSolver.h"

namespace posh::solver {

/// LL^T by CHOLMOD with an AMD ordering (CHOLMOD's default would also try METIS/NESDIS, which
/// costs analysis time and is no better on chain graphs). Simplicial by default; supernodal
/// only pays off on large dense supernodes, which GP chains do not have (see perf/solver.cpp).
/// CHOLMOD's own printing is silenced: a non-PD matrix is an expected event for LM.
class CholmodSolver final : public LinearSolver {
 public:
  enum class Mode { Simplicial, Supernodal };
  explicit CholmodSolver(Mode mode = Mode::Simplicial);
  ~CholmodSolver() override;

  std::string name() const override;
  void analyzePattern(const Eigen::SparseMatrix<double>& upper, int block_dim) override;
  bool factorize(const Eigen::SparseMatrix<double>& upper) override;
  bool solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) override;

 private:
  struct Impl;  // keeps cholmod.h out of this header
  Mode mode_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace posh::solver
