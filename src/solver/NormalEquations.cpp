#include "posh/solver/NormalEquations.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>
#include <string>

#include "posh/solver/Problem.h"

namespace posh::solver {

namespace {
// Process-wide so that a pattern id never repeats, even across Problem instances that happen to
// reuse an address: linear solvers key their symbolic analysis on it.
std::atomic<std::uint64_t> next_pattern_id{1};
}  // namespace

NormalEquations::NormalEquations(const Problem& problem) : problem_(problem) {}

bool NormalEquations::sync() {
  if (synced_version_ == problem_.structureVersion()) return false;
  rebuild();
  synced_version_ = problem_.structureVersion();
  return true;
}

std::pair<const int*, const int*> NormalEquations::offRows(int block_column) const {
  const int* first = off_rows_.data() + off_start_[static_cast<std::size_t>(block_column)];
  const int* last = off_rows_.data() + off_start_[static_cast<std::size_t>(block_column) + 1];
  return {first, last};
}

void NormalEquations::rebuild() {
  const Values& values = problem_.values_;
  const int n = values.blockDim();
  const int num_vars = static_cast<int>(values.size());
  const bool same_shape = pattern_id_ != 0 && block_dim_ == n && dimension_ == num_vars * n;
  block_dim_ = n;
  dimension_ = num_vars * n;

  // Off-diagonal blocks (row slot < column slot) as (column << 32 | row) codes, repeats included;
  // every diagonal block is present anyway so the matrix never lacks a column. Flat buffers
  // reused across rebuilds, because the pattern check after pruning needs them at every replan.
  layouts_.clear();
  layouts_.reserve(problem_.factors_.size());
  block_codes_.clear();
  std::size_t error_size = 0, jacobian_size = 0, num_pairs = 0;  // of the largest factor
  for (const auto& entry : problem_.factors_) {
    FactorLayout L;
    L.factor = entry.factor.get();
    L.num_keys = static_cast<int>(L.factor->keys().size());
    L.max_rows = L.factor->maxRows();
    L.constant = L.factor->constantJacobian();
    for (int k = 0; k < L.num_keys; ++k)
      L.slots[static_cast<std::size_t>(k)] =
          values.slot(L.factor->keys()[static_cast<std::size_t>(k)]);
    L.pair_begin = num_pairs;
    L.num_pairs = L.num_keys * (L.num_keys + 1) / 2;
    error_size = std::max(error_size, static_cast<std::size_t>(L.max_rows));
    jacobian_size = std::max(jacobian_size, static_cast<std::size_t>(L.num_keys) *
                                                static_cast<std::size_t>(L.max_rows) *
                                                static_cast<std::size_t>(n));
    num_pairs += static_cast<std::size_t>(L.num_pairs);
    for (int a = 0; a < L.num_keys; ++a)
      for (int b = a + 1; b < L.num_keys; ++b) {
        const auto sa = static_cast<std::uint64_t>(L.slots[static_cast<std::size_t>(a)]);
        const auto sb = static_cast<std::uint64_t>(L.slots[static_cast<std::size_t>(b)]);
        if (sa != sb) block_codes_.push_back(std::max(sa, sb) << 32 | std::min(sa, sb));
      }
    layouts_.push_back(L);
  }
  // Only factors went away, or came with blocks the pattern has (pruning: the root's prior moves,
  // hinges go): keep the pattern, so the linear solver keeps its analysis. Blocks no factor
  // touches any more stay as structural zeros; linearize() writes zeros there.
  bool reuse = same_shape && variables_version_ == problem_.variablesVersion();
  for (std::size_t i = 0; reuse && i < block_codes_.size(); ++i) {
    const auto [first, last] = offRows(static_cast<int>(block_codes_[i] >> 32));
    reuse = std::binary_search(first, last, static_cast<int>(block_codes_[i] & 0xffffffffu));
  }
  if (!reuse) buildPattern(num_vars);
  variables_version_ = problem_.variablesVersion();
  const int* outer = current_.matrix.outerIndexPtr();

  // Where each factor's Jacobian-product blocks land in valuePtr.
  pairs_.assign(num_pairs, PairLayout{});
  column_starts_.assign(num_pairs * static_cast<std::size_t>(n), 0);
  for (const FactorLayout& L : layouts_) {
    std::size_t p = L.pair_begin;
    for (int a = 0; a < L.num_keys; ++a)
      for (int b = a; b < L.num_keys; ++b, ++p) {
        PairLayout& P = pairs_[p];
        const int sa = L.slots[static_cast<std::size_t>(a)];
        const int sb = L.slots[static_cast<std::size_t>(b)];
        P.lo = sa <= sb ? a : b;
        P.hi = sa <= sb ? b : a;
        const int lo_slot = std::min(sa, sb), hi_slot = std::max(sa, sb);
        // Rank of the block row in its column; the diagonal block comes after the off-diagonal
        // ones, and lower_bound of the column's own slot lands exactly there.
        const auto [first, last] = offRows(hi_slot);
        const int rank = static_cast<int>(std::lower_bound(first, last, lo_slot) - first);
        P.column_starts = p * static_cast<std::size_t>(n);
        for (int c = 0; c < n; ++c)
          column_starts_[P.column_starts + static_cast<std::size_t>(c)] =
              outer[hi_slot * n + c] + rank * n;
      }
  }

  constant_valid_ = false;
  error_scratch_.assign(error_size, 0.0);
  jacobian_scratch_.assign(jacobian_size, 0.0);
  block_scratch_.setZero(n, n);
  trial_complete_ = false;
  if (reuse) {
    ++pattern_reuses_;
    return;
  }
  current_.gradient.setZero(dimension_);
  current_.hessian_diagonal.setZero(dimension_);
  trial_ = current_;
  pattern_id_ = next_pattern_id.fetch_add(1);
  ++pattern_builds_;
}

void NormalEquations::buildPattern(int num_vars) {
  const int n = block_dim_;
  // Bucket by column (counting sort), then sort and deduplicate each column's few rows: linear
  // in the number of factors, where a global sort was a third of the rebuild.
  off_start_.assign(static_cast<std::size_t>(num_vars) + 1, 0);
  for (const std::uint64_t code : block_codes_)
    ++off_start_[static_cast<std::size_t>(code >> 32) + 1];
  for (int b = 0; b < num_vars; ++b)
    off_start_[static_cast<std::size_t>(b) + 1] += off_start_[static_cast<std::size_t>(b)];
  off_rows_.resize(block_codes_.size());
  fill_.assign(off_start_.begin(), off_start_.end() - 1);
  for (const std::uint64_t code : block_codes_)
    off_rows_[static_cast<std::size_t>(fill_[static_cast<std::size_t>(code >> 32)]++)] =
        static_cast<int>(code & 0xffffffffu);
  int kept = 0;
  for (int b = 0; b < num_vars; ++b) {
    int* first = off_rows_.data() + off_start_[static_cast<std::size_t>(b)];
    int* last = off_rows_.data() + off_start_[static_cast<std::size_t>(b) + 1];
    std::sort(first, last);
    last = std::unique(first, last);
    off_start_[static_cast<std::size_t>(b)] = kept;  // b's old start is not needed any more
    int* dest = off_rows_.data() + kept;
    if (dest != first) std::copy(first, last, dest);  // leftwards: never overlaps badly
    kept += static_cast<int>(last - first);
  }
  off_start_[static_cast<std::size_t>(num_vars)] = kept;
  off_rows_.resize(static_cast<std::size_t>(kept));
  // Compressed column storage of the upper triangle. Column c of block column b holds, for each
  // off-diagonal block row a < b, the n entries a*n..a*n+n-1, then the diagonal block's c+1
  // entries b*n..b*n+c (the diagonal block is last because rows are sorted).
  const std::size_t nnz =
      static_cast<std::size_t>(n) * static_cast<std::size_t>(n) * off_rows_.size() +
      static_cast<std::size_t>(num_vars) * static_cast<std::size_t>(n * (n + 1) / 2);
  Eigen::SparseMatrix<double>& matrix = current_.matrix;
  matrix = Eigen::SparseMatrix<double>(dimension_, dimension_);
  matrix.resizeNonZeros(static_cast<Eigen::Index>(nnz));
  int* outer = matrix.outerIndexPtr();
  int* inner = matrix.innerIndexPtr();
  diagonal_index_.assign(static_cast<std::size_t>(dimension_), 0);
  int pos = 0;
  for (int b = 0; b < num_vars; ++b) {
    const auto [first, last] = offRows(b);
    for (int c = 0; c < n; ++c) {
      const int col = b * n + c;
      outer[col] = pos;
      for (const int* row = first; row != last; ++row)
        for (int r = 0; r < n; ++r) inner[pos++] = *row * n + r;
      for (int r = 0; r <= c; ++r) inner[pos++] = b * n + r;
      diagonal_index_[static_cast<std::size_t>(col)] = pos - 1;
    }
  }
  outer[dimension_] = pos;
  std::fill(matrix.valuePtr(), matrix.valuePtr() + nnz, 0.0);
}

namespace {
// A Jacobian block of R rows and N columns (row-major, as factors write it).
template <int R, int N>
Eigen::Map<const Eigen::Matrix<double, R, N, Eigen::RowMajor>> fixedRows(const double* j) {
  return Eigen::Map<const Eigen::Matrix<double, R, N, Eigen::RowMajor>>(j);
}
}  // namespace

template <int N>
void NormalEquations::addPairs(const FactorLayout& L, int rows, double* const* js, double* dest) {
  using JacobianBlock = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, N, Eigen::RowMajor>>;
  const int n = block_dim_;
  for (int p = 0; p < L.num_pairs; ++p) {
    const PairLayout& P = pairs_[L.pair_begin + static_cast<std::size_t>(p)];
    const JacobianBlock Jlo(js[P.lo], rows, n);
    const JacobianBlock Jhi(js[P.hi], rows, n);
    const int* starts = column_starts_.data() + P.column_starts;
    const bool diagonal = P.lo == P.hi;
    // lazyProduct: coefficient-based, never allocates, fastest for these tiny blocks.
    if constexpr (N == Eigen::Dynamic) {
      block_scratch_.noalias() = Jlo.transpose().lazyProduct(Jhi);
      for (int c = 0; c < n; ++c) {
        double* col = dest + starts[c];
        const int rmax = diagonal ? c + 1 : n;
        for (int r = 0; r < rmax; ++r) col[r] += block_scratch_(r, c);
      }
    } else {
      // Obstacle hinges mostly have one or two rows: a fixed row count turns the product's
      // runtime-length inner loop into straight-line code (same terms, same order, same result).
      Eigen::Matrix<double, N, N> B;
      if (rows == 1) {
        B.noalias() = fixedRows<1, N>(js[P.lo]).transpose().lazyProduct(fixedRows<1, N>(js[P.hi]));
      } else if (rows == 2) {
        B.noalias() = fixedRows<2, N>(js[P.lo]).transpose().lazyProduct(fixedRows<2, N>(js[P.hi]));
      } else {
        B.noalias() = Jlo.transpose().lazyProduct(Jhi);
      }
      for (int c = 0; c < N; ++c) {
        double* col = dest + starts[c];
        const int rmax = diagonal ? c + 1 : N;
        for (int r = 0; r < rmax; ++r) col[r] += B(r, c);
      }
    }
  }
}

template <int N>
double NormalEquations::linearizeImpl(const Eigen::VectorXd& x, double stop_above,
                                      Linearization& out) {
  using JacobianBlock = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, N, Eigen::RowMajor>>;
  const int n = block_dim_;
  const std::size_t nnz = static_cast<std::size_t>(out.matrix.nonZeros());
  // Evaluates factor L at x with Jacobians into the scratch buffers; returns its row count.
  const double* xs[Factor::kMaxKeys];
  double* js[Factor::kMaxKeys];
  auto evaluate = [&](const FactorLayout& L) {
    for (int k = 0; k < L.num_keys; ++k) {
      xs[k] = x.data() + L.slots[static_cast<std::size_t>(k)] * n;
      js[k] = jacobian_scratch_.data() +
              static_cast<std::size_t>(k) * static_cast<std::size_t>(L.max_rows * n);
    }
    const int rows = L.factor->evaluate(xs, n, error_scratch_.data(), js);
    if (rows < 0 || rows > L.max_rows)
      throw std::logic_error("Factor returned " + std::to_string(rows) + " rows, maxRows() is " +
                             std::to_string(L.max_rows));
    return rows;
  };
  // J^T J of the factors with constant Jacobians, once per structure.
  if (!constant_valid_) {
    constant_values_.assign(nnz, 0.0);
    for (const FactorLayout& L : layouts_)
      if (L.constant) addPairs<N>(L, evaluate(L), js, constant_values_.data());
    constant_valid_ = true;
  }
  double* values = out.matrix.valuePtr();
  std::copy(constant_values_.begin(), constant_values_.end(), values);
  Eigen::VectorXd& gradient = out.gradient;
  gradient.setZero();
  double cost = 0.0;
  std::size_t evaluated = 0;
  for (const FactorLayout& L : layouts_) {
    // A distance-heavy problem takes milliseconds to linearise: poll the caller's condition.
    if ((++evaluated & 31u) == 0 && interrupt_ && (*interrupt_)()) {
      return std::numeric_limits<double>::infinity();
    }
    const int rows = evaluate(L);
    if (rows == 0) continue;
    const Eigen::Map<const Eigen::VectorXd> ev(error_scratch_.data(), rows);
    cost += 0.5 * ev.squaredNorm();
    if (cost > stop_above) return cost;  // every term is >= 0: the rest can only add
    for (int k = 0; k < L.num_keys; ++k) {
      auto g = gradient.segment(L.slots[static_cast<std::size_t>(k)] * n, n);
      if constexpr (N != Eigen::Dynamic) {
        if (rows == 1) {
          g.noalias() += fixedRows<1, N>(js[k]).transpose() * ev[0];
          continue;
        }
        if (rows == N) {  // e.g. GP priors: one row per state entry
          g.noalias() += fixedRows<N, N>(js[k]).transpose().lazyProduct(
              Eigen::Map<const Eigen::Matrix<double, N, 1>>(error_scratch_.data()));
          continue;
        }
      }
      const JacobianBlock J(js[k], rows, n);
      g.noalias() += J.transpose().lazyProduct(ev);
    }
    if (!L.constant) addPairs<N>(L, rows, js, values);
  }
  for (int i = 0; i < dimension_; ++i)
    out.hessian_diagonal[i] = values[diagonal_index_[static_cast<std::size_t>(i)]];
  return cost;
}

double NormalEquations::linearizeInto(const Eigen::VectorXd& x, double stop_above,
                                      Linearization& out) {
  sync();
  if (x.size() != dimension_) throw std::invalid_argument("NormalEquations: x has the wrong size");
  switch (fixed_size_kernels_ ? block_dim_ : 0) {
    case 2:
      return linearizeImpl<2>(x, stop_above, out);
    case 4:
      return linearizeImpl<4>(x, stop_above, out);
    case 6:
      return linearizeImpl<6>(x, stop_above, out);
    default:
      return linearizeImpl<Eigen::Dynamic>(x, stop_above, out);
  }
}

double NormalEquations::linearize(const Eigen::VectorXd& x) {
  trial_complete_ = false;
  return linearizeInto(x, std::numeric_limits<double>::infinity(), current_);
}

double NormalEquations::linearizeTrial(const Eigen::VectorXd& x, double stop_above) {
  trial_complete_ = false;
  const double cost = linearizeInto(x, stop_above, trial_);
  // linearizeInto() may have rebuilt the structure (sync), which resets trial_complete_; a cost
  // above the bound means it stopped early (or would have been rejected anyway).
  trial_complete_ = !(cost > stop_above);
  return cost;
}

void NormalEquations::acceptTrial() {
  if (!trial_complete_ || synced_version_ != problem_.structureVersion())
    throw std::logic_error("NormalEquations::acceptTrial: no complete trial linearisation");
  current_.matrix.swap(trial_.matrix);
  current_.gradient.swap(trial_.gradient);
  current_.hessian_diagonal.swap(trial_.hessian_diagonal);
  trial_complete_ = false;
}

double NormalEquations::evaluateCost(const Eigen::VectorXd& x, double stop_above) {
  sync();
  if (x.size() != dimension_)
    throw std::invalid_argument("NormalEquations::evaluateCost: x has the wrong size");
  const int n = block_dim_;
  double cost = 0.0;
  for (const FactorLayout& L : layouts_) {
    const double* xs[Factor::kMaxKeys];
    for (int k = 0; k < L.num_keys; ++k)
      xs[k] = x.data() + L.slots[static_cast<std::size_t>(k)] * n;
    double* e = error_scratch_.data();
    const int rows = L.factor->evaluate(xs, n, e, nullptr);
    if (rows < 0 || rows > L.max_rows)
      throw std::logic_error("Factor returned " + std::to_string(rows) + " rows, maxRows() is " +
                             std::to_string(L.max_rows));
    cost += 0.5 * Eigen::Map<const Eigen::VectorXd>(e, rows).squaredNorm();
    if (cost > stop_above) return cost;  // every term is >= 0: the rest can only add
  }
  return cost;
}

void NormalEquations::setDamping(const Eigen::VectorXd& damping) {
  double* values = current_.matrix.valuePtr();
  for (int i = 0; i < dimension_; ++i)
    values[diagonal_index_[static_cast<std::size_t>(i)]] =
        current_.hessian_diagonal[i] + damping[i];
}

}  // namespace posh::solver
