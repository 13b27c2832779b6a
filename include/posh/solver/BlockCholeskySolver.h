#pragma once
/// @file
/// Block-sparse Cholesky with small dense blocks: the LM back-end for GP trajectory graphs.

#include <cstddef>
#include <vector>

#include "posh/solver/LinearSolver.h"

namespace posh::solver {

/// LL^T of a matrix made of n x n blocks (n = the state dimension 2d: 4 in 2D, 6 in 3D), with
/// an AMD ordering of the *block* graph and every block stored dense.
///
/// Why: GP graphs are block-sparse with tiny blocks. Scalar simplicial factorisations (Eigen,
/// CHOLMOD) pay index bookkeeping per scalar and permute the whole matrix on every factorize();
/// here the symbolic work (ordering, elimination tree, fill pattern, where every entry of A and
/// every update lands) is done once in analyzePattern(), and factorize() is a gather of A's
/// values followed by fixed-size block kernels (n = 2, 4, 6 unrolled; other n dynamic).
class BlockCholeskySolver final : public LinearSolver {
 public:
  std::string name() const override { return "block_cholesky"; }
  /// @throws std::invalid_argument if block_dim < 1 or does not divide the dimension.
  void analyzePattern(const Eigen::SparseMatrix<double>& upper, int block_dim) override;
  bool factorize(const Eigen::SparseMatrix<double>& upper) override;
  bool solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) override;

  /// Number of n x n blocks in L, diagonal included (fill statistics for benchmarks).
  std::size_t factorBlocks() const { return block_rows_.size(); }

  /// Whether the 4 x 4 (2D) kernels may use AVX2 + FMA when the CPU has them (default true; the
  /// library is built for baseline x86-64 and picks the kernels at run time). Off forces the
  /// portable kernels, e.g. to compare the two in tests and benchmarks. Results differ between
  /// the two in the last bits (fused multiply-add rounds once).
  void setUseAvx2(bool enabled) { use_avx2_ = enabled; }
  /// True if factorize() uses the AVX2 kernels for 4 x 4 blocks on this CPU.
  bool usesAvx2() const;

 private:
  template <int N>
  bool factorizeImpl();
  template <int N>
  // x <- A^-1 b through work_ (b in the caller's order, permuted in and out here).
  void solveImpl(const Eigen::VectorXd& b, Eigen::VectorXd& x);

  int n_ = 0;               // block dimension
  int blocks_ = 0;          // number of block columns
  Eigen::Index nnz_ = 0;    // nonzeros of the analysed upper triangle (pattern check)
  std::vector<int> order_;  // order_[k] = original block eliminated k-th
  // L in block compressed columns (permuted indices): column j's blocks are
  // column_start_[j] .. column_start_[j+1]-1, the diagonal first, then rows ascending.
  std::vector<int> column_start_;
  std::vector<int> block_rows_;
  std::vector<double> values_;  // n*n per block, column-major
  // values_ index of every nonzero of A's upper triangle, in A's storage order.
  std::vector<std::size_t> scatter_;
  std::vector<int> zero_blocks_;  // blocks the scatter leaves partly unwritten
  // For column j's off-diagonal blocks (i, k) with i >= k: the block of L(i, k), listed per
  // column in loop order; update_start_[j] is column j's first entry.
  std::vector<int> update_start_;
  std::vector<int> update_target_;
  mutable Eigen::VectorXd work_;
  bool factorized_ = false;
  bool use_avx2_ = true;
};

}  // namespace posh::solver
