#include "posh/solver/BlockCholeskySolver.h"

#include <Eigen/OrderingMethods>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define POSH_BLOCK_CHOLESKY_AVX2 1
#endif

namespace posh::solver {

namespace {

#ifdef POSH_BLOCK_CHOLESKY_AVX2
// 4 x 4 kernels with AVX2 + FMA for the 2D state blocks, chosen at run time (the library itself
// is built for baseline x86-64). One 4-double column per register: 16 fused multiply-adds per
// block product where the baseline build's SSE2 code needs 32 multiplies and 32 adds. Only these
// leaf functions use the target attribute, with intrinsics and no Eigen code, so no inline Eigen
// function is ever compiled for AVX2 behind the back of a baseline caller.

// C -= A B^T, column-major 4 x 4; C must not overlap A or B (A and B may be the same block).
__attribute__((target("avx2,fma"))) void subtractProductTransposed4(const double* a,
                                                                    const double* b, double* c) {
  const __m256d a0 = _mm256_loadu_pd(a), a1 = _mm256_loadu_pd(a + 4);
  const __m256d a2 = _mm256_loadu_pd(a + 8), a3 = _mm256_loadu_pd(a + 12);
  for (int k = 0; k < 4; ++k) {  // column k of A B^T = sum_m A(:, m) B(k, m)
    __m256d acc = _mm256_loadu_pd(c + 4 * k);
    acc = _mm256_fnmadd_pd(a0, _mm256_broadcast_sd(b + k), acc);
    acc = _mm256_fnmadd_pd(a1, _mm256_broadcast_sd(b + 4 + k), acc);
    acc = _mm256_fnmadd_pd(a2, _mm256_broadcast_sd(b + 8 + k), acc);
    acc = _mm256_fnmadd_pd(a3, _mm256_broadcast_sd(b + 12 + k), acc);
    _mm256_storeu_pd(c + 4 * k, acc);
  }
}

// A <- A B, column-major 4 x 4, in place.
__attribute__((target("avx2,fma"))) void multiplyInPlace4(double* a, const double* b) {
  const __m256d a0 = _mm256_loadu_pd(a), a1 = _mm256_loadu_pd(a + 4);
  const __m256d a2 = _mm256_loadu_pd(a + 8), a3 = _mm256_loadu_pd(a + 12);
  for (int k = 0; k < 4; ++k) {  // column k of A B = sum_m A(:, m) B(m, k)
    __m256d acc = _mm256_mul_pd(a0, _mm256_broadcast_sd(b + 4 * k));
    acc = _mm256_fmadd_pd(a1, _mm256_broadcast_sd(b + 4 * k + 1), acc);
    acc = _mm256_fmadd_pd(a2, _mm256_broadcast_sd(b + 4 * k + 2), acc);
    acc = _mm256_fmadd_pd(a3, _mm256_broadcast_sd(b + 4 * k + 3), acc);
    _mm256_storeu_pd(a + 4 * k, acc);
  }
}

bool cpuHasAvx2Fma() {
  static const bool has = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return has;
}
#endif

template <int N>
using BlockMap = Eigen::Map<Eigen::Matrix<double, N, N>>;
template <int N>
using VectorMap = Eigen::Map<Eigen::Matrix<double, N, 1>>;

// In-place Cholesky of the lower triangle of a column-major n x n block (the upper triangle is
// neither read nor written). The diagonal keeps 1 / L(k, k), so that the kernels below multiply
// instead of divide. False unless every pivot is positive and finite.
template <int N>
bool denseCholesky(double* a, int n) {
  for (int k = 0; k < n; ++k) {
    double d = a[k * n + k];
    for (int m = 0; m < k; ++m) d -= a[m * n + k] * a[m * n + k];
    if (!(d > 0.0) || !std::isfinite(d)) return false;
    const double inv = 1.0 / std::sqrt(d);
    a[k * n + k] = inv;
    for (int i = k + 1; i < n; ++i) {
      double s = a[k * n + i];
      for (int m = 0; m < k; ++m) s -= a[m * n + i] * a[m * n + k];
      a[k * n + i] = s * inv;
    }
  }
  return true;
}

// X <- X L^-T for a column-major n x n X and the factor L of denseCholesky (inverse diagonal).
template <int N>
void solveRightLowerTransposed(const double* l, double* x, int n) {
  for (int c = 0; c < n; ++c) {
    const double inv = l[c * n + c];
    for (int r = 0; r < n; ++r) {
      double s = x[c * n + r];
      for (int m = 0; m < c; ++m) s -= x[m * n + r] * l[m * n + c];
      x[c * n + r] = s * inv;
    }
  }
}

// L^-1 of the factor of denseCholesky (lower triangle, inverse diagonal); zero above.
template <int N>
Eigen::Matrix<double, N, N> lowerInverse(const double* l) {
  Eigen::Matrix<double, N, N> inv = Eigen::Matrix<double, N, N>::Zero();
  for (int c = 0; c < N; ++c) {
    inv(c, c) = l[c * N + c];
    for (int r = c + 1; r < N; ++r) {
      double s = 0.0;
      for (int m = c; m < r; ++m) s -= l[m * N + r] * inv(m, c);
      inv(r, c) = s * l[r * N + r];
    }
  }
  return inv;
}

// y <- L^-1 y.
template <int N>
void forwardSubstitute(const double* l, double* y, int n) {
  for (int r = 0; r < n; ++r) {
    double s = y[r];
    for (int m = 0; m < r; ++m) s -= l[m * n + r] * y[m];
    y[r] = s * l[r * n + r];
  }
}

// y <- L^-T y.
template <int N>
void backSubstitute(const double* l, double* y, int n) {
  for (int r = n - 1; r >= 0; --r) {
    double s = y[r];
    for (int m = r + 1; m < n; ++m) s -= l[r * n + m] * y[m];
    y[r] = s * l[r * n + r];
  }
}

}  // namespace

void BlockCholeskySolver::analyzePattern(const Eigen::SparseMatrix<double>& upper, int block_dim) {
  factorized_ = false;
  if (block_dim < 1 || upper.rows() != upper.cols() || upper.rows() % block_dim != 0)
    throw std::invalid_argument("BlockCholeskySolver: a square matrix whose dimension (" +
                                std::to_string(upper.rows()) + ") is a multiple of block_dim (" +
                                std::to_string(block_dim) + ") is required");
  n_ = block_dim;
  blocks_ = static_cast<int>(upper.rows()) / n_;
  nnz_ = upper.nonZeros();
  const int* outer = upper.outerIndexPtr();
  const int* inner = upper.innerIndexPtr();

  // The distinct off-diagonal blocks (row block < column block, as A is upper), then AMD on the
  // block graph (AMDOrdering symmetrises the pattern itself): the elimination order of the blocks.
  std::vector<std::pair<int, int>> block_pairs;
  std::vector<int> seen(static_cast<std::size_t>(blocks_), -1);  // seen[br] = last bc listing it
  for (int c = 0; c < upper.cols(); ++c) {
    const int bc = c / n_;
    for (int p = outer[c]; p < outer[c + 1]; ++p) {
      const int br = inner[p] / n_;
      if (br < bc && seen[static_cast<std::size_t>(br)] != bc) {
        seen[static_cast<std::size_t>(br)] = bc;
        block_pairs.emplace_back(br, bc);
      }
    }
  }
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(block_pairs.size() + static_cast<std::size_t>(blocks_));
  for (int b = 0; b < blocks_; ++b) triplets.emplace_back(b, b, 1.0);
  for (const auto& [br, bc] : block_pairs) triplets.emplace_back(br, bc, 1.0);
  Eigen::SparseMatrix<double> pattern(blocks_, blocks_);
  pattern.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> amd;
  Eigen::AMDOrdering<int>()(pattern, amd);
  // Eigen's orderings return P^-1 (new -> old), as SimplicialCholesky uses them.
  order_.assign(amd.indices().data(), amd.indices().data() + blocks_);
  std::vector<int> position(static_cast<std::size_t>(blocks_));
  for (int k = 0; k < blocks_; ++k) position[static_cast<std::size_t>(order_[k])] = k;

  // Strictly lower block pattern of the permuted matrix, by column (flat: lower_start, lower_rows).
  std::vector<int> lower_start(static_cast<std::size_t>(blocks_) + 1, 0);
  std::vector<int> lower_rows(block_pairs.size());
  for (int pass = 0; pass < 2; ++pass) {
    for (const auto& [br, bc] : block_pairs) {
      const int pr = position[static_cast<std::size_t>(br)];
      const int pc = position[static_cast<std::size_t>(bc)];
      const auto column = static_cast<std::size_t>(std::min(pr, pc));
      if (pass == 0)
        ++lower_start[column + 1];
      else
        lower_rows[static_cast<std::size_t>(lower_start[column]++)] = std::max(pr, pc);
    }
    if (pass == 0) {
      for (int j = 0; j < blocks_; ++j)
        lower_start[static_cast<std::size_t>(j) + 1] += lower_start[static_cast<std::size_t>(j)];
    } else {  // the fill advanced every start to the next column's
      for (int j = blocks_; j > 0; --j)
        lower_start[static_cast<std::size_t>(j)] = lower_start[static_cast<std::size_t>(j) - 1];
      lower_start[0] = 0;
    }
  }

  // Symbolic factorisation: column j of L = A's column j plus its elimination-tree children's
  // columns (their rows below j). Children as linked lists: first_child[j], next_sibling[c].
  std::vector<int> first_child(static_cast<std::size_t>(blocks_), -1);
  std::vector<int> next_sibling(static_cast<std::size_t>(blocks_), -1);
  std::vector<int> mark(static_cast<std::size_t>(blocks_), -1);
  block_rows_.reserve(static_cast<std::size_t>(blocks_) + lower_rows.size());
  column_start_.assign(1, 0);
  block_rows_.clear();
  for (int j = 0; j < blocks_; ++j) {
    const std::size_t begin = block_rows_.size();
    block_rows_.push_back(j);
    mark[static_cast<std::size_t>(j)] = j;
    auto add = [&](int i) {
      if (mark[static_cast<std::size_t>(i)] != j) {
        mark[static_cast<std::size_t>(i)] = j;
        block_rows_.push_back(i);
      }
    };
    for (int q = lower_start[static_cast<std::size_t>(j)];
         q < lower_start[static_cast<std::size_t>(j) + 1]; ++q)
      add(lower_rows[static_cast<std::size_t>(q)]);
    for (int c = first_child[static_cast<std::size_t>(j)]; c >= 0;
         c = next_sibling[static_cast<std::size_t>(c)])
      for (int q = column_start_[static_cast<std::size_t>(c)] + 1;
           q < column_start_[static_cast<std::size_t>(c) + 1]; ++q)
        add(block_rows_[static_cast<std::size_t>(q)]);
    std::sort(block_rows_.begin() + static_cast<std::ptrdiff_t>(begin) + 1, block_rows_.end());
    column_start_.push_back(static_cast<int>(block_rows_.size()));
    if (block_rows_.size() > begin + 1) {  // parent = first row below the diagonal
      const auto parent = static_cast<std::size_t>(block_rows_[begin + 1]);
      next_sibling[static_cast<std::size_t>(j)] = first_child[parent];
      first_child[parent] = j;
    }
  }

  // Block index of L(i, k); every column is sorted (diagonal first, rows ascending).
  auto blockIndex = [&](int i, int k) {
    const auto first = block_rows_.begin() + column_start_[static_cast<std::size_t>(k)];
    const auto last = block_rows_.begin() + column_start_[static_cast<std::size_t>(k) + 1];
    const auto it = std::lower_bound(first, last, i);
    if (it == last || *it != i) throw std::logic_error("BlockCholeskySolver: symbolic fill bug");
    return static_cast<int>(it - block_rows_.begin());
  };

  update_start_.assign(1, 0);
  update_target_.clear();
  for (int j = 0; j < blocks_; ++j) {
    const int begin = column_start_[static_cast<std::size_t>(j)] + 1;
    const int end = column_start_[static_cast<std::size_t>(j) + 1];
    for (int a = begin; a < end; ++a)
      for (int b = begin; b <= a; ++b)
        update_target_.push_back(blockIndex(block_rows_[static_cast<std::size_t>(a)],
                                            block_rows_[static_cast<std::size_t>(b)]));
    update_start_.push_back(static_cast<int>(update_target_.size()));
  }

  // Where every stored entry of A goes; the diagonal blocks keep their lower triangle.
  const std::size_t nn = static_cast<std::size_t>(n_) * static_cast<std::size_t>(n_);
  scatter_.resize(static_cast<std::size_t>(nnz_));
  for (int c = 0; c < upper.cols(); ++c) {
    const int pc = position[static_cast<std::size_t>(c / n_)];
    int last_block_row = -1, bi = 0;  // a column's entries come in runs of one block row
    for (int p = outer[c]; p < outer[c + 1]; ++p) {
      const int r = inner[p];
      const int pr = position[static_cast<std::size_t>(r / n_)];
      if (r / n_ != last_block_row) {
        last_block_row = r / n_;
        bi = pr > pc ? blockIndex(pr, pc)
                     : (pr < pc ? blockIndex(pc, pr) : column_start_[static_cast<std::size_t>(pr)]);
      }
      int row = r % n_, col = c % n_;
      if (pr < pc || (pr == pc && row < col)) std::swap(row, col);  // stored in the lower part
      scatter_[static_cast<std::size_t>(p)] =
          static_cast<std::size_t>(bi) * nn + static_cast<std::size_t>(col * n_ + row);
    }
  }
  // Blocks that the scatter does not overwrite completely (fill-in, sparse blocks of A, diagonal
  // blocks whose lower triangle A leaves partly empty) must be zeroed before each gather.
  std::vector<int> covered(block_rows_.size(), 0);
  std::vector<char> written(block_rows_.size() * nn, 0);  // distinct positions only
  for (const std::size_t target : scatter_)
    if (!written[target]) {
      written[target] = 1;
      ++covered[target / nn];
    }
  zero_blocks_.clear();
  for (int j = 0; j < blocks_; ++j)
    for (int q = column_start_[static_cast<std::size_t>(j)];
         q < column_start_[static_cast<std::size_t>(j) + 1]; ++q) {
      const bool diagonal = q == column_start_[static_cast<std::size_t>(j)];
      const int full = diagonal ? n_ * (n_ + 1) / 2 : n_ * n_;
      if (covered[static_cast<std::size_t>(q)] < full) zero_blocks_.push_back(q);
    }
  values_.assign(block_rows_.size() * nn, 0.0);
  work_.resize(upper.rows());
}

bool BlockCholeskySolver::factorize(const Eigen::SparseMatrix<double>& upper) {
  factorized_ = false;
  if (upper.nonZeros() != nnz_ || upper.rows() != static_cast<Eigen::Index>(blocks_) * n_)
    throw std::logic_error("BlockCholeskySolver::factorize: pattern differs from the analysed one");
  // No finiteness pre-check: every entry of A reaches a pivot (an off-diagonal block updates its
  // row's diagonal block), and a non-finite pivot fails denseCholesky.
  const double* a = upper.valuePtr();
  const std::size_t nn = static_cast<std::size_t>(n_) * static_cast<std::size_t>(n_);
  for (const int q : zero_blocks_)
    std::fill_n(values_.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(q) * nn), nn,
                0.0);
  for (std::size_t p = 0; p < scatter_.size(); ++p) values_[scatter_[p]] = a[p];
  switch (n_) {
    case 2:
      factorized_ = factorizeImpl<2>();
      break;
    case 4:
      factorized_ = factorizeImpl<4>();
      break;
    case 6:
      factorized_ = factorizeImpl<6>();
      break;
    default:
      factorized_ = factorizeImpl<Eigen::Dynamic>();
  }
  return factorized_;
}

template <int N>
bool BlockCholeskySolver::factorizeImpl() {
  const int n = N == Eigen::Dynamic ? n_ : N;
  const std::size_t nn = static_cast<std::size_t>(n) * static_cast<std::size_t>(n);
  double* v = values_.data();
  auto block = [&](int q) { return v + static_cast<std::size_t>(q) * nn; };
#ifdef POSH_BLOCK_CHOLESKY_AVX2
  const bool avx2 = N == 4 && use_avx2_ && cpuHasAvx2Fma();
#else
  constexpr bool avx2 = false;
#endif
  for (int j = 0; j < blocks_; ++j) {
    const int begin = column_start_[static_cast<std::size_t>(j)];
    const int end = column_start_[static_cast<std::size_t>(j) + 1];
    double* ljj = block(begin);
    if (!denseCholesky<N>(ljj, n)) return false;
    if constexpr (N == Eigen::Dynamic) {
      for (int q = begin + 1; q < end; ++q) solveRightLowerTransposed<N>(ljj, block(q), n);
    } else if (begin + 1 < end) {
      // L_ij <- A_ij L_jj^-T as a product with the explicit inverse: one small triangular
      // inversion per column, then a fixed-size (vectorised) product per block instead of a
      // scalar substitution per block.
      const Eigen::Matrix<double, N, N> inv_t = lowerInverse<N>(ljj).transpose();
      if (avx2) {
#ifdef POSH_BLOCK_CHOLESKY_AVX2
        if constexpr (N == 4)
          for (int q = begin + 1; q < end; ++q) multiplyInPlace4(block(q), inv_t.data());
#endif
      } else {
        for (int q = begin + 1; q < end; ++q) {
          BlockMap<N> lij(block(q), n, n);
          const Eigen::Matrix<double, N, N> product = lij.lazyProduct(inv_t);
          lij = product;
        }
      }
    }
    // Right-looking update of the trailing blocks this column touches.
    const int* target = update_target_.data() + update_start_[static_cast<std::size_t>(j)];
    for (int a = begin + 1; a < end; ++a) {
      const double* lij = block(a);
      if (avx2) {
#ifdef POSH_BLOCK_CHOLESKY_AVX2
        if constexpr (N == 4)
          for (int b = begin + 1; b <= a; ++b, ++target)
            subtractProductTransposed4(lij, block(b), block(*target));
#endif
        continue;
      }
      const Eigen::Map<const Eigen::Matrix<double, N, N>> mij(lij, n, n);
      for (int b = begin + 1; b <= a; ++b, ++target) {
        const BlockMap<N> lkj(block(b), n, n);
        BlockMap<N> lik(block(*target), n, n);
        lik.noalias() -= mij.lazyProduct(lkj.transpose());
      }
    }
  }
  return true;
}

bool BlockCholeskySolver::usesAvx2() const {
#ifdef POSH_BLOCK_CHOLESKY_AVX2
  return use_avx2_ && cpuHasAvx2Fma();
#else
  return false;
#endif
}

bool BlockCholeskySolver::solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) {
  if (!factorized_ || b.size() != work_.size()) return false;
  x.resize(b.size());
  switch (n_) {
    case 2:
      solveImpl<2>(b, x);
      break;
    case 4:
      solveImpl<4>(b, x);
      break;
    case 6:
      solveImpl<6>(b, x);
      break;
    default:
      solveImpl<Eigen::Dynamic>(b, x);
  }
  return x.allFinite();
}

template <int N>
void BlockCholeskySolver::solveImpl(const Eigen::VectorXd& b, Eigen::VectorXd& x) {
  const int n = N == Eigen::Dynamic ? n_ : N;
  const std::size_t nn = static_cast<std::size_t>(n) * static_cast<std::size_t>(n);
  const double* v = values_.data();
  Eigen::VectorXd& y = work_;
  auto segment = [&](int block) { return y.data() + static_cast<std::ptrdiff_t>(block) * n; };
  // Into elimination order (fixed-size block copies).
  for (int k = 0; k < blocks_; ++k)
    VectorMap<N>(segment(k), n) = Eigen::Map<const Eigen::Matrix<double, N, 1>>(
        b.data() + static_cast<std::ptrdiff_t>(order_[static_cast<std::size_t>(k)]) * n, n);
  for (int j = 0; j < blocks_; ++j) {  // L z = y
    const int begin = column_start_[static_cast<std::size_t>(j)];
    const int end = column_start_[static_cast<std::size_t>(j) + 1];
    forwardSubstitute<N>(v + static_cast<std::size_t>(begin) * nn, segment(j), n);
    const VectorMap<N> yj(segment(j), n);
    for (int q = begin + 1; q < end; ++q) {
      VectorMap<N> yi(segment(block_rows_[static_cast<std::size_t>(q)]), n);
      yi.noalias() -=
          Eigen::Map<const Eigen::Matrix<double, N, N>>(v + static_cast<std::size_t>(q) * nn, n, n)
              .lazyProduct(yj);
    }
  }
  for (int j = blocks_ - 1; j >= 0; --j) {  // L^T x = z
    const int begin = column_start_[static_cast<std::size_t>(j)];
    const int end = column_start_[static_cast<std::size_t>(j) + 1];
    VectorMap<N> yj(segment(j), n);
    for (int q = begin + 1; q < end; ++q) {
      const VectorMap<N> yi(segment(block_rows_[static_cast<std::size_t>(q)]), n);
      yj.noalias() -=
          Eigen::Map<const Eigen::Matrix<double, N, N>>(v + static_cast<std::size_t>(q) * nn, n, n)
              .transpose()
              .lazyProduct(yi);
    }
    backSubstitute<N>(v + static_cast<std::size_t>(begin) * nn, segment(j), n);
  }
  for (int k = 0; k < blocks_; ++k)  // back to the caller's order
    VectorMap<N>(x.data() + static_cast<std::ptrdiff_t>(order_[static_cast<std::size_t>(k)]) * n,
                 n) = VectorMap<N>(segment(k), n);
}

}  // namespace posh::solver
