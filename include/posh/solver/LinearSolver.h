#pragma once
/// @file
/// Sparse symmetric positive-definite back-ends for the LM step, behind one interface.

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <memory>
#include <string>
#include <vector>

namespace posh::solver {

/// Solves A x = b for a sparse symmetric positive-definite A given by its *upper* triangle in
/// compressed column storage (as NormalEquations::matrix() provides).
///
/// Protocol: analyzePattern() once per sparsity pattern (fill-reducing ordering + symbolic
/// factorisation), then factorize() for every new set of numeric values with that same pattern,
/// then solve() any number of times. Implementations use an AMD ordering, so a graph whose
/// chains share a root does not fill in.
/// Not thread-safe; one instance per optimiser.
class LinearSolver {
 public:
  virtual ~LinearSolver() = default;

  /// Name accepted by makeLinearSolver().
  virtual std::string name() const = 0;
  /// Symbolic analysis of A's pattern. The pattern must stay the same until the next call.
  /// `block_dim` is the size of A's square blocks (one per variable, NormalEquations::blockDim());
  /// scalar back-ends ignore it.
  virtual void analyzePattern(const Eigen::SparseMatrix<double>& upper, int block_dim) = 0;
  /// Numeric factorisation of A (same pattern as analysed). @return false if A is not
  /// (numerically) positive definite or the factorisation failed; never throws for that.
  virtual bool factorize(const Eigen::SparseMatrix<double>& upper) = 0;
  /// x = A^-1 b with the last successful factorisation. @return false on failure.
  virtual bool solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) = 0;
};

/// Names of the available back-ends: "block_cholesky" (our block-sparse LL^T, see
/// BlockCholeskySolver), "cholmod" (CHOLMOD simplicial LL^T), "cholmod_supernodal" (CHOLMOD
/// supernodal LL^T), "eigen_ldlt" (Eigen SimplicialLDLT).
std::vector<std::string> linearSolverNames();

/// The back-end chosen by perf/solver.cpp for the GP systems: "block_cholesky".
std::string defaultLinearSolverName();

/// Create a back-end by name. @throws std::invalid_argument for an unknown name (the message
/// lists the valid ones).
std::unique_ptr<LinearSolver> makeLinearSolver(const std::string& name);

}  // namespace posh::solver
