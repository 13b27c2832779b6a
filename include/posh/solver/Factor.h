#pragma once
/// @file
/// The abstract least-squares term of the sparse core (in the spirit of GTSAM's
/// NoiseModelFactor): a factor names its variables, and evaluates its *whitened* error e and the
/// Jacobian blocks de/dx_k, so that its cost is 0.5 * ||e||^2. Whitening (e.g. multiplying by a
/// square-root information matrix) is the factor's job, the optimiser only sees unit-weight rows.

#include <Eigen/Core>

#include <cstddef>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "posh/solver/Types.h"

namespace posh::solver {

class Factor {
 public:
  /// Most variables a single factor may touch (a GP factor uses 2, priors 1).
  static constexpr int kMaxKeys = 4;

  /// @param keys the variables this factor depends on, 1..kMaxKeys distinct keys, in the order
  ///        in which evaluate() receives them.
  /// @param max_rows upper bound (>= 1) on the number of error rows evaluate() ever returns;
  ///        the optimiser preallocates buffers of that size once per graph structure.
  Factor(std::vector<Key> keys, int max_rows) : keys_(std::move(keys)), max_rows_(max_rows) {
    if (keys_.empty() || static_cast<int>(keys_.size()) > kMaxKeys)
      throw std::invalid_argument("Factor: needs 1.." + std::to_string(kMaxKeys) + " keys");
    for (std::size_t a = 0; a < keys_.size(); ++a)
      for (std::size_t b = a + 1; b < keys_.size(); ++b)
        if (keys_[a] == keys_[b]) throw std::invalid_argument("Factor: duplicate key");
    if (max_rows_ < 1) throw std::invalid_argument("Factor: max_rows must be >= 1");
  }
  virtual ~Factor() = default;
  Factor(const Factor&) = delete;
  Factor& operator=(const Factor&) = delete;

  const std::vector<Key>& keys() const { return keys_; }
  int maxRows() const { return max_rows_; }

  /// Evaluate the whitened error and, optionally, its Jacobian blocks.
  ///
  /// @param x          x[k] points to the value block of keys()[k] (block_dim doubles).
  /// @param block_dim  size of every variable block of the problem (e.g. 2D = 4 or 6).
  /// @param error      out: maxRows() doubles; the first `rows` are written.
  /// @param jacobians  nullptr when only the error is wanted; otherwise jacobians[k] points to a
  ///                   row-major maxRows() x block_dim buffer (row r starts at r * block_dim) that
  ///                   receives de/dx_k in its first `rows` rows. Rows beyond `rows` are ignored.
  /// @return `rows`, the number of error rows of this evaluation, 0 <= rows <= maxRows(). It may
  ///         change between evaluations (e.g. one hinge row per obstacle within a cut-off).
  ///
  /// Must not allocate in steady state (it is called every iteration).
  ///
  /// Thread-safety: evaluate() is const, but a const call is safe to make concurrently on the
  /// same object only for factors whose evaluation is pure arithmetic on x and their own
  /// immutable data (PriorFactor, GpPriorFactor, WorkspaceBoundsFactor; tested in
  /// tests/factors/test_factor_threads.cpp). Factors that read an external source inherit its
  /// thread-safety: the obstacle factors query a distance::DistanceSource, and SceneDistance
  /// (which refits its broadphase lazily) must be used by one thread at a time. The solver
  /// evaluates factors from one thread.
  virtual int evaluate(const double* const* x, int block_dim, double* error,
                       double* const* jacobians) const = 0;

  /// True if the row count and the Jacobian blocks never depend on x (a linear error, e.g. a GP
  /// prior). The optimiser then forms this factor's J^T J once per graph structure. A factor
  /// that says so must keep its Jacobian fixed for its whole lifetime.
  virtual bool constantJacobian() const { return false; }

 private:
  std::vector<Key> keys_;
  int max_rows_;
};

/// Row-major map of a Jacobian block buffer with `Rows` rows (or Eigen::Dynamic) and `Cols`
/// columns, for factor implementations: JacobianMap<4, 4> J(jacobians[0]);
template <int Rows, int Cols>
using JacobianMap = Eigen::Map<Eigen::Matrix<double, Rows, Cols, Eigen::RowMajor>>;

/// Read-only map of a variable block of known size: ConstVectorMap<4> xi(x[0]);
template <int N>
using ConstVectorMap = Eigen::Map<const Eigen::Matrix<double, N, 1>>;

/// Writable map of the error buffer: VectorMap<4> e(error);
template <int N>
using VectorMap = Eigen::Map<Eigen::Matrix<double, N, 1>>;

}  // namespace posh::solver
