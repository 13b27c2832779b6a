#pragma once
// A uniform cell grid over axis-aligned boxes (internal to SceneDistance): cell k lists, in
// ascending order, every box that overlaps it. SceneDistance builds one over the obstacles'
// inflated bounding balls at the poses of one time (its single-time cache) and one per group of
// prepared query times over the balls swept through the group (prepareTimes), so a query tests
// only its cell's obstacles: the one implementation of the grid and of its cell-sizing rule.
// Exact by construction: a point inside a box maps into the box's
// cell range, because the cell coordinate is monotone in the point.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <utility>
#include <vector>

namespace posh::scene::detail {

class CellGrid {
 public:
  /// Smallest cell edge [m], most cells, most (cell, box) entries (so that huge boxes cannot
  /// make the grid huge: 8 MB).
  static constexpr double kMinCell = 0.25;
  static constexpr std::size_t kMaxCells = std::size_t{1} << 16;
  static constexpr std::size_t kMaxItems = std::size_t{1} << 20;

  /// Builds the grid over boxes [lo[i], hi[i]], i < n, in `dim` (2 or 3) axes (z ignored in 2D),
  /// with cells of at least `min_edge` [m]: the finest cells within both budgets (at most
  /// `max_cells` cells, capped at kMaxCells: a grid rebuilt often over few boxes spread far
  /// apart asks for fewer, so that its cost follows the boxes, not their extent). Reuses its
  /// buffers, so rebuilding a grid of the same size does not allocate. Returns false, and
  /// leaves the grid invalid (valid() false: the caller scans instead), when the boxes' extent
  /// is not finite in double precision, e.g. a scene built in code with obstacles near +-1e308
  /// (the loader's range, SceneLimits.h, keeps loaded scenes far from that). The cell count is
  /// computed in double and compared before any conversion, so it never overflows an int, and
  /// the coarsening loop is bounded.
  bool build(int dim, const Eigen::Vector3d* lo, const Eigen::Vector3d* hi, std::size_t n,
             double min_edge, std::size_t max_cells = kMaxCells) {
    const double cell_budget =
        static_cast<double>(std::max<std::size_t>(1, std::min(max_cells, kMaxCells)));
    dim_ = dim;
    valid_ = false;
    Eigen::Vector3d all_lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d all_hi = -all_lo;
    for (std::size_t i = 0; i < n; ++i) {
      all_lo = all_lo.cwiseMin(lo[i]);
      all_hi = all_hi.cwiseMax(hi[i]);
    }
    if (n == 0) all_lo = all_hi = Eigen::Vector3d::Zero();
    if (dim == 2) all_lo.z() = all_hi.z() = 0.0;
    for (int a = 0; a < dim; ++a) {
      if (!std::isfinite(all_lo[a]) || !std::isfinite(all_hi[a]) ||
          !std::isfinite(all_hi[a] - all_lo[a])) {
        return false;
      }
    }
    origin_ = all_lo;
    size_[0] = size_[1] = size_[2] = 1;
    auto range = [&](std::size_t i, int a, long& first, long& last) {
      first = std::max(0L, coordinate(a, lo[i][a]));
      last = std::min(static_cast<long>(size_[a]) - 1, coordinate(a, hi[i][a]));
    };
    // Each pass grows the edge by 1.5; 2000 passes grow it by 1e352, past any finite extent,
    // so the last pass always has a single cell.
    std::size_t cells = 0;
    double edge = std::max(min_edge, kMinCell);
    for (int pass = 0;; ++pass, edge *= 1.5) {
      if (pass == 2000 || !std::isfinite(edge)) return false;
      inv_cell_ = 1.0 / edge;
      double count = 1.0;
      for (int a = 0; a < dim; ++a) count *= std::floor((all_hi[a] - all_lo[a]) / edge) + 1.0;
      if (!(count <= cell_budget)) continue;
      cells = 1;
      for (int a = 0; a < dim; ++a) {
        size_[a] = static_cast<int>(std::floor((all_hi[a] - all_lo[a]) / edge)) + 1;
        cells *= static_cast<std::size_t>(size_[a]);
      }
      std::size_t items = 0;
      for (std::size_t i = 0; i < n; ++i) {
        std::size_t spanned = 1;
        for (int a = 0; a < dim; ++a) {
          long first = 0, last = 0;
          range(i, a, first, last);
          spanned *= static_cast<std::size_t>(std::max(0L, last - first + 1));
        }
        items += spanned;
      }
      if (items <= std::max(kMaxItems, n) || cells == 1) break;
    }
    // Two passes (count, then fill) in box order, so every cell's list is ascending.
    cell_start_.assign(cells + 1, 0);
    for (int pass = 0; pass < 2; ++pass) {
      for (std::size_t i = 0; i < n; ++i) {
        long first[3] = {0, 0, 0}, last[3] = {0, 0, 0};
        for (int a = 0; a < dim; ++a) range(i, a, first[a], last[a]);
        for (long z = first[2]; z <= last[2]; ++z)
          for (long y = first[1]; y <= last[1]; ++y)
            for (long x = first[0]; x <= last[0]; ++x) {
              const std::size_t k = static_cast<std::size_t>((z * size_[1] + y) * size_[0] + x);
              if (pass == 0)
                ++cell_start_[k + 1];
              else
                items_[static_cast<std::size_t>(cell_start_[k]++)] = i;
            }
      }
      if (pass == 0) {
        for (std::size_t k = 0; k < cells; ++k) cell_start_[k + 1] += cell_start_[k];
        items_.resize(static_cast<std::size_t>(cell_start_[cells]));
      } else {  // the fill advanced every start to the next cell's: shift back
        for (std::size_t k = cells; k > 0; --k) cell_start_[k] = cell_start_[k - 1];
        cell_start_[0] = 0;
      }
    }
    valid_ = true;
    return true;
  }

  /// Whether the last build() succeeded; cell() may only be called on a valid grid.
  bool valid() const { return valid_; }

  /// The boxes of p's cell, or an empty range when p lies outside the grid (then it is inside
  /// no box).
  std::pair<const std::size_t*, const std::size_t*> cell(const Eigen::Vector3d& p) const {
    long k = 0;
    for (int a = dim_ - 1; a >= 0; --a) {
      const long x = coordinate(a, p[a]);
      if (x < 0 || x >= size_[a]) return {nullptr, nullptr};
      k = k * size_[a] + x;
    }
    const std::size_t* items = items_.data();
    return {items + cell_start_[static_cast<std::size_t>(k)],
            items + cell_start_[static_cast<std::size_t>(k) + 1]};
  }

  /// Calls visit(box) for every box listed in a cell that the box [lo, hi] overlaps: every box
  /// that overlaps [lo, hi] at least once (a box spanning several of those cells once per cell;
  /// the caller removes the repeats). Exact for the same reason as cell(): a point in both boxes
  /// lies in a cell of both ranges. Visits nothing for an empty or NaN [lo, hi].
  template <class Visit>
  void forEachInBox(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, Visit&& visit) const {
    long first[3] = {0, 0, 0}, last[3] = {0, 0, 0};
    for (int a = 0; a < dim_; ++a) {
      if (!(lo[a] <= hi[a])) return;
      first[a] = std::max(0L, coordinate(a, lo[a]));
      last[a] = std::min(static_cast<long>(size_[a]) - 1, coordinate(a, hi[a]));
      if (first[a] > last[a]) return;
    }
    for (long z = first[2]; z <= last[2]; ++z)
      for (long y = first[1]; y <= last[1]; ++y)
        for (long x = first[0]; x <= last[0]; ++x) {
          const std::size_t k = static_cast<std::size_t>((z * size_[1] + y) * size_[0] + x);
          for (int j = cell_start_[k]; j < cell_start_[k + 1]; ++j) {
            visit(items_[static_cast<std::size_t>(j)]);
          }
        }
  }

 private:
  // Cell coordinate of x along axis a (may lie outside [0, size[a])). Clamped first, so a
  // far-away, infinite or NaN point cannot overflow the conversion (NaN lands outside).
  long coordinate(int a, double x) const {
    double v = (x - origin_[a]) * inv_cell_;
    v = v > -1e9 ? std::min(v, 1e9) : -1e9;
    const long i = static_cast<long>(v);  // truncates towards zero: floor for v < 0 below
    return i - (static_cast<double>(i) > v ? 1 : 0);
  }

  bool valid_ = false;
  int dim_ = 2;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  double inv_cell_ = 1.0;
  int size_[3] = {1, 1, 1};
  std::vector<int> cell_start_ = std::vector<int>(2, 0);
  std::vector<std::size_t> items_;
};

}  // namespace posh::scene::detail
