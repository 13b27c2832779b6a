#pragma once
/// @file
/// Eigen SimplicialLDLT back-end (header-only dependency, no SuiteSparse needed).

#include <Eigen/SparseCholesky>

#include "posh/solver/LinearSolver.h"

namespace posh::solver {

/// LDL^T by Eigen's SimplicialLDLT with an AMD ordering. LDL^T itself succeeds on indefinite
/// matrices, so factorize() additionally rejects any non-positive or non-finite pivot of D:
/// LM needs a descent direction, i.e. a positive-definite system.
class EigenLdltSolver final : public LinearSolver {
 public:
  std::string name() const override { return "eigen_ldlt"; }
  void analyzePattern(const Eigen::SparseMatrix<double>& upper, int block_dim) override;
  bool factorize(const Eigen::SparseMatrix<double>& upper) override;
  bool solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) override;

 private:
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Upper, Eigen::AMDOrdering<int>> ldlt_;
  bool factorized_ = false;
};

}  // namespace posh::solver
