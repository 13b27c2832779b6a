#pragma once
// Exact Euclidean distance transform on a regular grid of cells (lower envelope of parabolas,
// Felzenszwalb and Huttenlocher 2012), in 1 to 3 dimensions. One implementation for every
// distance field of the project: the OMPL adapter's GridDistanceField (sampled validity
// checkers) and the scene layer's occupancy maps. Header-only so that util stays a plain
// interface layer.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace posh::util {

/// Exact 1D squared Euclidean distance transform: d[q] = min_p (q - p)^2 + f[p], in cell units.
/// f[p] = +infinity marks "no site"; if every f[p] is infinite, so is every d[q]. v, z are
/// scratch buffers (resized here, reused across calls to avoid allocations).
inline void distanceTransform1D(const double* f, double* d, int n, std::vector<int>& v,
                                std::vector<double>& z) {
  const double inf = std::numeric_limits<double>::infinity();
  v.assign(n, 0);
  z.assign(n + 1, 0.0);
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (f[q] == inf) continue;
    if (k < 0) {
      k = 0;
      v[0] = q;
      z[0] = -inf;
      z[1] = inf;
      continue;
    }
    double s;
    for (;;) {
      const int p = v[k];
      s = ((f[q] + q * q) - (f[p] + p * p)) / (2.0 * (q - p));
      if (s <= z[k] && k > 0) {
        --k;
      } else {
        break;
      }
    }
    if (s <= z[k]) {  // k == 0 and the new parabola dominates everywhere
      v[0] = q;
      z[0] = -inf;
      z[1] = inf;
      continue;
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = inf;
  }
  if (k < 0) {
    std::fill(d, d + n, inf);
    return;
  }
  int j = 0;
  for (int q = 0; q < n; ++q) {
    while (z[j + 1] < q) ++j;
    const double dq = q - v[j];
    d[q] = dq * dq + f[v[j]];
  }
}

/// Squared distance (cells^2) from each cell to the nearest cell with mask == target; +infinity
/// where there is none. Cells are x fastest: index (k * n[1] + j) * n[0] + i; n[a] >= 1.
inline std::vector<double> squaredDistanceTo(const std::vector<char>& mask, char target,
                                             const int n[3]) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> g(mask.size());
  for (std::size_t i = 0; i < mask.size(); ++i) g[i] = mask[i] == target ? 0.0 : inf;
  std::vector<double> line_in, line_out;
  std::vector<int> v;
  std::vector<double> z;
  const int stride[3] = {1, n[0], n[0] * n[1]};
  for (int axis = 0; axis < 3; ++axis) {
    const int len = n[axis];
    if (len == 1) continue;
    line_in.resize(len);
    line_out.resize(len);
    const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
    for (int i2 = 0; i2 < n[a2]; ++i2) {
      for (int i1 = 0; i1 < n[a1]; ++i1) {
        const std::size_t base =
            static_cast<std::size_t>(i1) * stride[a1] + static_cast<std::size_t>(i2) * stride[a2];
        for (int q = 0; q < len; ++q)
          line_in[q] = g[base + static_cast<std::size_t>(q) * stride[axis]];
        distanceTransform1D(line_in.data(), line_out.data(), len, v, z);
        for (int q = 0; q < len; ++q)
          g[base + static_cast<std::size_t>(q) * stride[axis]] = line_out[q];
      }
    }
  }
  return g;
}

/// Signed distance at the cell centres [m] of a free/blocked mask (free = 1, blocked = 0):
/// free cells get the distance to the nearest blocked cell centre, blocked cells minus the
/// distance to the nearest free one, each less half a cell, so that the zero level lies between
/// the two cell centres. Where the other set is empty the value is +far (free) or -far (blocked).
inline std::vector<double> signedDistanceField(const std::vector<char>& free_mask, const int n[3],
                                               double cell, double far) {
  const std::vector<double> to_blocked = squaredDistanceTo(free_mask, 0, n);
  const std::vector<double> to_free = squaredDistanceTo(free_mask, 1, n);
  std::vector<double> sdf(free_mask.size());
  for (std::size_t c = 0; c < free_mask.size(); ++c) {
    if (free_mask[c]) {
      sdf[c] = std::isfinite(to_blocked[c]) ? cell * (std::sqrt(to_blocked[c]) - 0.5) : far;
    } else {
      sdf[c] = std::isfinite(to_free[c]) ? -cell * (std::sqrt(to_free[c]) - 0.5) : -far;
    }
  }
  return sdf;
}

}  // namespace posh::util
