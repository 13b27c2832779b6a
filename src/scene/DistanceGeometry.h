#pragma once
// Exact signed distances from a point to primitive shapes, each in the shape's own frame.
// Private helpers of SceneDistance (see SceneDistance.cpp for why they exist: FCL 0.7's
// signed-distance path is inexact or aborts for penetrating pairs, docs/design.md §7).
//
// Conventions, common to every routine:
//  - the return value is the signed distance [m] from the point to the surface, negative inside;
//  - `g` receives the unit gradient of that distance w.r.t. the point, in the same frame. Inside a
//    shape it is the shortest way out (nearest face normal). Where the gradient is undefined (on
//    a medial axis, at the centre of a sphere, exactly on an edge from inside) a deterministic
//    valid choice is made: the first candidate in a fixed order, or +x. Never NaN, never zero.
//  - no allocation, no branches on anything but the geometry.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

namespace posh::scene::detail {

/// One edge of a convex polygon, counter-clockwise, in the polygon frame [m].
struct PolygonEdge {
  Eigen::Vector2d a;      ///< start vertex
  Eigen::Vector2d e;      ///< b - a
  Eigen::Vector2d n;      ///< outward unit normal (e rotated by -90 deg for CCW order)
  double inv_len2 = 0.0;  ///< 1 / |e|^2
};

/// Disc (2D) or ball (3D) of radius r centred at the origin.
template <int N>
inline double pointBall(const Eigen::Matrix<double, N, 1>& q, double r,
                        Eigen::Matrix<double, N, 1>& g) {
  const double n = q.norm();
  if (n > 0.0) {
    g = q / n;
  } else {
    // Centre: every direction is a shortest way out; +x is the deterministic pick.
    g.setZero();
    g[0] = 1.0;
  }
  return n - r;
}

/// Axis-aligned box with half extents h > 0 centred at the origin (N = 2: rectangle).
template <int N>
inline double pointBox(const Eigen::Matrix<double, N, 1>& q, const Eigen::Matrix<double, N, 1>& h,
                       Eigen::Matrix<double, N, 1>& g) {
  // over_k = signed distance to the slab |x_k| <= h_k.
  Eigen::Matrix<double, N, 1> diff;
  bool outside = false;
  for (int k = 0; k < N; ++k) {
    const double over = std::abs(q[k]) - h[k];
    if (over > 0.0) {
      outside = true;
      diff[k] = std::copysign(over, q[k]);
    } else {
      diff[k] = 0.0;
    }
  }
  if (outside) {
    const double d = diff.norm();
    // d can only be 0 here through underflow of a denormal excess; then the point is on the
    // surface for all practical purposes and the inside branch below gives a valid normal.
    if (d > 0.0) {
      g = diff / d;
      return d;
    }
  }
  // Inside (or on the surface): the nearest face is the slab with the largest (least negative)
  // excess; ties go to the lowest axis so the medial axis gets a deterministic normal.
  int best = 0;
  double best_over = std::abs(q[0]) - h[0];
  for (int k = 1; k < N; ++k) {
    const double over = std::abs(q[k]) - h[k];
    if (over > best_over) {
      best_over = over;
      best = k;
    }
  }
  g.setZero();
  g[best] = q[best] >= 0.0 ? 1.0 : -1.0;
  return std::min(best_over, 0.0);
}

/// Solid cylinder of radius r, axis along z, from z = -hl to z = +hl.
inline double pointCylinder(const Eigen::Vector3d& q, double r, double hl, Eigen::Vector3d& g) {
  const double rho = std::sqrt(q.x() * q.x() + q.y() * q.y());
  double ux = 1.0, uy = 0.0;  // radial unit vector; +x on the axis (deterministic)
  if (rho > 0.0) {
    ux = q.x() / rho;
    uy = q.y() / rho;
  }
  const double dr = rho - r;               // signed distance to the infinite cylinder
  const double dz = std::abs(q.z()) - hl;  // signed distance to the slab
  const double sz = q.z() >= 0.0 ? 1.0 : -1.0;
  if (dr > 0.0 && dz > 0.0) {
    // Nearest point on the rim circle.
    const double d = std::sqrt(dr * dr + dz * dz);
    g = Eigen::Vector3d(dr * ux, dr * uy, dz * sz) / d;
    return d;
  }
  // Outside through one face only, or inside (the larger of two non-positive excesses is the
  // nearest face); ties go to the mantle.
  if (dz > dr) {
    g = Eigen::Vector3d(0.0, 0.0, sz);
    return dz;
  }
  g = Eigen::Vector3d(ux, uy, 0.0);
  return dr;
}

/// Capsule: the points within r of the segment z in [-hl, hl] on the z axis.
inline double pointCapsule(const Eigen::Vector3d& q, double r, double hl, Eigen::Vector3d& g) {
  const double z = std::min(std::max(q.z(), -hl), hl);
  const Eigen::Vector3d v(q.x(), q.y(), q.z() - z);
  return pointBall<3>(v, r, g);
}

/// Convex polygon given by its CCW edges (at least 3).
inline double pointPolygon(const Eigen::Vector2d& q, const PolygonEdge* edges, int count,
                           Eigen::Vector2d& g) {
  // One pass: the largest edge-line distance s decides inside/outside (for a convex polygon the
  // point is inside iff every s <= 0, and then -max s is the exact depth, attained on that edge);
  // outside, the nearest boundary point lies on an edge facing the point (s > 0), so only those
  // segments are measured.
  double s_max = -std::numeric_limits<double>::infinity();
  int k_max = 0;
  double best2 = std::numeric_limits<double>::infinity();
  Eigen::Vector2d best_diff(0.0, 0.0);
  for (int k = 0; k < count; ++k) {
    const PolygonEdge& edge = edges[k];
    const Eigen::Vector2d w = q - edge.a;
    const double s = edge.n.dot(w);
    if (s > s_max) {
      s_max = s;
      k_max = k;
    }
    if (s > 0.0) {
      double t = w.dot(edge.e) * edge.inv_len2;
      t = std::min(std::max(t, 0.0), 1.0);
      const Eigen::Vector2d diff = w - t * edge.e;
      const double d2 = diff.squaredNorm();
      if (d2 < best2) {
        best2 = d2;
        best_diff = diff;
      }
    }
  }
  if (s_max > 0.0) {
    const double d = std::sqrt(best2);
    if (d > 0.0) {
      g = best_diff / d;
      return d;
    }
  }
  g = edges[k_max].n;
  return std::min(s_max, 0.0);
}

}  // namespace posh::scene::detail
