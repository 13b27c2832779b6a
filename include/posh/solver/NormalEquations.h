#pragma once
/// @file
/// Sparse Gauss-Newton normal equations J^T J dx = -J^T e with a cached pattern.

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <utility>
#include <vector>

#include "posh/solver/Factor.h"

namespace posh::solver {

class Problem;

/// Assembles H = J^T J (upper triangle only, compressed column storage) and g = J^T e for a
/// Problem. The sparsity pattern, each factor's slots in H's valuePtr(), and every error and
/// Jacobian buffer are computed once per problem structure (sync()); linearize() then performs no
/// heap allocation. A structure change that keeps every variable's slot and needs no new block
/// (factors removed, e.g. by pruning) keeps the pattern and patternId(), so a linear solver keeps
/// its symbolic analysis; only the factors' slots are recomputed. The pattern always contains every
/// variable's full diagonal block, so a variable no factor touches yields a zero (damped: positive)
/// diagonal, never a missing column.
///
/// Owned by its Problem (Problem::normalEquations()). Not thread-safe.
class NormalEquations {
 public:
  explicit NormalEquations(const Problem& problem);
  NormalEquations(const NormalEquations&) = delete;
  NormalEquations& operator=(const NormalEquations&) = delete;

  /// Rebuild the pattern and buffers if the problem's structure changed since the last build.
  /// @return true if it rebuilt.
  bool sync();

  /// Number of unknowns (numVariables * blockDim) of the current pattern.
  int dimension() const { return dimension_; }
  /// Size of one variable's block (the matrix is made of blockDim x blockDim blocks).
  int blockDim() const { return block_dim_; }

  /// Evaluate every factor with Jacobians at x (slot order, dimension() doubles), fill H and g.
  /// Damping previously set is cleared (H holds the plain J^T J). @return the cost
  /// sum 0.5 ||e_k||^2 (may be non-finite if a factor returns non-finite values).
  /// @throws std::logic_error if a factor reports more rows than its maxRows().
  double linearize(const Eigen::VectorXd& x);

  /// Linearise at a trial point x into a second set of buffers, leaving matrix(), gradient()
  /// and hessianDiagonal() untouched; acceptTrial() then makes it current. This is what LM does
  /// with a trial step: the cost decides acceptance, and an accepted point needs its
  /// linearisation anyway, so evaluating the factors once with Jacobians replaces a cost-only
  /// evaluation followed by a full one (every distance query made twice).
  /// Stops early like evaluateCost() once the partial cost exceeds `stop_above`; such a trial
  /// cannot be accepted. @return the cost (the partial sum when stopped early), bit-identical to
  /// evaluateCost(x) and linearize(x).
  double linearizeTrial(const Eigen::VectorXd& x,
                        double stop_above = std::numeric_limits<double>::infinity());
  /// Cancellation hook polled every 32 factors by linearize() and linearizeTrial() (nullptr:
  /// none). When it returns true the linearisation stops and returns +infinity: an interrupted
  /// trial cannot be accepted, and an interrupted linearize() leaves H and g incomplete (the
  /// caller must not solve with them). The function must outlive its use.
  void setInterrupt(const std::function<bool()>* interrupt) { interrupt_ = interrupt; }

  /// Make the last linearizeTrial() the current linearisation (O(1): swaps buffers; damping is
  /// cleared as after linearize()).
  /// @throws std::logic_error if there is no complete trial (none, stopped early, or the
  /// structure or another linearisation came in between).
  void acceptTrial();

  /// Cost at x without Jacobians; does not touch H or g.
  /// Stops early, returning the partial sum, once that exceeds `stop_above` (the terms are
  /// non-negative, so the full cost would exceed it too): a caller that only needs to know
  /// whether x beats a bound saves the rest of the evaluation.
  double evaluateCost(const Eigen::VectorXd& x,
                      double stop_above = std::numeric_limits<double>::infinity());

  /// Upper triangle of J^T J + diag(damping) (see setDamping), compressed column storage.
  const Eigen::SparseMatrix<double>& matrix() const { return current_.matrix; }
  /// J^T e from the last linearize() (or accepted trial).
  const Eigen::VectorXd& gradient() const { return current_.gradient; }
  /// Diagonal of the undamped J^T J from the last linearize().
  const Eigen::VectorXd& hessianDiagonal() const { return current_.hessian_diagonal; }

  /// Set matrix()'s diagonal to hessianDiagonal() + damping (damping has dimension() entries).
  /// Only the diagonal is rewritten, so trying another LM lambda costs O(n), not O(nnz).
  void setDamping(const Eigen::VectorXd& damping);

  /// Identifier of the current pattern, unique over the process lifetime; a linear solver's
  /// symbolic analysis is valid as long as this does not change.
  std::uint64_t patternId() const { return pattern_id_; }
  /// How many times the pattern has been built.
  std::size_t patternBuilds() const { return pattern_builds_; }
  /// How many structure changes kept the pattern (and patternId()): factors removed, or added
  /// on blocks the pattern has, with every variable in its slot.
  std::size_t patternReuses() const { return pattern_reuses_; }

  /// Use the fixed-size assembly kernels for block sizes 2, 4, 6 (default true). Off forces the
  /// dynamic-size kernel; exists so perf/solver.cpp can measure what fixed sizes buy.
  void setFixedSizeKernels(bool enabled) { fixed_size_kernels_ = enabled; }

 private:
  struct FactorLayout {
    const Factor* factor = nullptr;
    int num_keys = 0;
    int max_rows = 0;
    bool constant = false;  // Factor::constantJacobian(): J^T J is in constant_values_
    std::array<int, Factor::kMaxKeys> slots{};
    std::size_t pair_begin = 0;  // into pairs_
    int num_pairs = 0;
  };
  struct PairLayout {
    int lo = 0;                     // index into the factor's keys of the block row (smaller slot)
    int hi = 0;                     // index of the block column (larger or equal slot)
    std::size_t column_starts = 0;  // into column_starts_: blockDim entries, one per column
  };

  // H (upper triangle with its pattern), g and diag(H) of one linearisation point.
  struct Linearization {
    Eigen::SparseMatrix<double> matrix;
    Eigen::VectorXd gradient;
    Eigen::VectorXd hessian_diagonal;
  };

  void rebuild();
  // The matrix structure (off_start_, off_rows_, diagonal_index_, current_.matrix) from
  // block_codes_, for num_vars variables of block_dim_.
  void buildPattern(int num_vars);
  // Block rows of the off-diagonal blocks in one block column of the pattern, ascending.
  std::pair<const int*, const int*> offRows(int block_column) const;
  // Fills `out` at x; stops (leaving `out` partial) once the cost exceeds stop_above.
  template <int N>
  double linearizeImpl(const Eigen::VectorXd& x, double stop_above, Linearization& out);
  double linearizeInto(const Eigen::VectorXd& x, double stop_above, Linearization& out);
  // Adds the factor's J^T J blocks (rows rows, Jacobians js) to the value array dest.
  template <int N>
  void addPairs(const FactorLayout& L, int rows, double* const* js, double* dest);

  const Problem& problem_;
  std::uint64_t synced_version_ = 0;
  std::uint64_t pattern_id_ = 0;
  std::size_t pattern_builds_ = 0;
  std::size_t pattern_reuses_ = 0;
  std::uint64_t variables_version_ = 0;  // Problem::variablesVersion() at the last sync
  int block_dim_ = 0;
  int dimension_ = 0;
  bool fixed_size_kernels_ = true;

  std::vector<FactorLayout> layouts_;
  // rebuild() scratch, kept so that a rebuild after pruning does not allocate: the distinct
  // off-diagonal blocks and, per block column, their block rows (CSR).
  std::vector<std::uint64_t> block_codes_;
  std::vector<int> off_start_;
  std::vector<int> off_rows_;
  std::vector<int> fill_;
  std::vector<PairLayout> pairs_;
  std::vector<int> column_starts_;   // valuePtr offset of a block's entries in one column
  std::vector<int> diagonal_index_;  // valuePtr offset of each diagonal entry
  // Scratch for one factor's error and Jacobian blocks (block k at k * max_rows * blockDim),
  // sized for the largest factor: each factor is folded into H and g right after it is
  // evaluated, so per-factor buffers (megabytes for a forest graph, zeroed on every pattern
  // change) would only cost cache misses and page faults.
  // Sum of J^T J over the factors with constant Jacobians (the matrix's value layout), computed at
  // the first linearize() after a pattern change: every later one starts from it instead of
  // from zero and skips those factors' products (GP priors and priors, half of the assembly).
  std::vector<double> constant_values_;
  bool constant_valid_ = false;
  std::vector<double> error_scratch_;
  std::vector<double> jacobian_scratch_;
  Eigen::MatrixXd block_scratch_;  // for block sizes without a fixed-size kernel

  Linearization current_;
  Linearization trial_;  // same pattern as current_; see linearizeTrial()
  bool trial_complete_ = false;
  const std::function<bool()>* interrupt_ = nullptr;
};

}  // namespace posh::solver
