#pragma once
// Shared pieces of the SceneDistance tests: scene builders, random shapes, and INDEPENDENT
// analytic reference distances written in world coordinates (they do not use the library's
// helpers, nor its local-frame formulation).

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include "posh/scene/DynamicScene.h"
#include "posh/scene/Scene.h"

namespace posh::scene::testing {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// A reference distance plus how far the point is from a kink of d (medial axis inside, the
/// surface itself): gradients are only checked where `kink_margin` is comfortable.
struct Reference {
  double d = 0.0;             ///< signed distance [m]
  double kink_margin = kInf;  ///< [m]
};

inline Scene emptyScene(int dimension, double half_extent = 60.0) {
  Scene s;
  s.name = "distance_test";
  s.workspace.dimension = dimension;
  s.workspace.lower = Vec3(-half_extent, -half_extent, dimension == 3 ? -half_extent : 0.0);
  s.workspace.upper = Vec3(half_extent, half_extent, dimension == 3 ? half_extent : 0.0);
  s.robot.radius = 0.5;
  s.start = Vec3(-half_extent + 1.0, 0.0, 0.0);
  s.goal = Vec3(half_extent - 1.0, 0.0, 0.0);
  s.horizon.duration = 10.0;
  s.horizon.dt = 0.5;
  return s;
}

inline Eigen::Matrix3d rotZ(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

inline Eigen::Matrix3d rpy(double r, double p, double y) {
  return (Eigen::AngleAxisd(y, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(p, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(r, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// ---- independent reference geometry (world frame) -------------------------------------------

inline double segmentDistance2D(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                                const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

inline double segmentDistance3D(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

/// Convex polygon given by its world vertices in CCW order: boundary distance from segments,
/// sign from the orientation test; kink margin from the edge-line depths when inside.
inline Reference refPolygon(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& world) {
  const std::size_t n = world.size();
  double boundary = kInf;
  bool inside = true;
  std::vector<double> line_depths;
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Vector2d& a = world[k];
    const Eigen::Vector2d& b = world[(k + 1) % n];
    boundary = std::min(boundary, segmentDistance2D(p, a, b));
    const Eigen::Vector2d e = b - a, w = p - a;
    const double cross = e.x() * w.y() - e.y() * w.x();  // > 0: p left of the edge (inside)
    if (cross < 0.0) inside = false;
    line_depths.push_back(cross / e.norm());
  }
  Reference r;
  r.d = inside ? -boundary : boundary;
  r.kink_margin = std::abs(r.d);
  if (inside) {
    std::sort(line_depths.begin(), line_depths.end());
    r.kink_margin = std::min(r.kink_margin, line_depths[1] - line_depths[0]);
  }
  return r;
}

inline std::vector<Eigen::Vector2d> boxCorners(const Eigen::Vector2d& c, double w, double h,
                                               double angle) {
  const Eigen::Rotation2Dd R(angle);
  std::vector<Eigen::Vector2d> out;
  for (const auto& s : {Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, -1), Eigen::Vector2d(1, 1),
                        Eigen::Vector2d(-1, 1)}) {
    out.push_back(c + R * Eigen::Vector2d(0.5 * w * s.x(), 0.5 * h * s.y()));
  }
  return out;
}

inline Reference refBall(const Eigen::Vector3d& p, const Eigen::Vector3d& c, double r) {
  Reference ref;
  const double n = (p - c).norm();
  ref.d = n - r;
  ref.kink_margin = std::min(std::abs(ref.d), ref.d < 0 ? n : kInf);
  return ref;
}

/// Box with centre c, orientation R (columns = box axes) and full sizes `size`: the nearest point
/// is the clamp along each box axis; inside, the depth is the smallest face-plane distance.
inline Reference refBox3D(const Eigen::Vector3d& p, const Eigen::Vector3d& c,
                          const Eigen::Matrix3d& R, const Eigen::Vector3d& size) {
  Eigen::Vector3d nearest = c;
  std::vector<double> face_depths;
  bool inside = true;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d u = R.col(i);
    const double l = (p - c).dot(u), h = 0.5 * size[i];
    nearest += std::clamp(l, -h, h) * u;
    if (std::abs(l) > h) inside = false;
    face_depths.push_back(h - l);
    face_depths.push_back(h + l);
  }
  Reference ref;
  std::sort(face_depths.begin(), face_depths.end());
  ref.d = inside ? -face_depths[0] : (p - nearest).norm();
  ref.kink_margin = std::abs(ref.d);
  if (inside) ref.kink_margin = std::min(ref.kink_margin, face_depths[1] - face_depths[0]);
  return ref;
}

inline Reference refCylinder(const Eigen::Vector3d& p, const Eigen::Vector3d& c,
                             const Eigen::Vector3d& axis, double r, double length) {
  const double hl = 0.5 * length;
  const double l = (p - c).dot(axis);
  const double rho = ((p - c) - l * axis).norm();
  Reference ref;
  const double out_r = std::max(rho - r, 0.0), out_z = std::max(std::abs(l) - hl, 0.0);
  if (out_r > 0.0 || out_z > 0.0) {
    ref.d = std::hypot(out_r, out_z);
    ref.kink_margin = ref.d;
  } else {
    std::vector<double> depths = {r - rho, hl - l, hl + l};
    std::sort(depths.begin(), depths.end());
    ref.d = -depths[0];
    ref.kink_margin = std::min({-ref.d, depths[1] - depths[0], rho});
  }
  return ref;
}

inline Reference refCapsule(const Eigen::Vector3d& p, const Eigen::Vector3d& c,
                            const Eigen::Vector3d& axis, double r, double length) {
  const double s = segmentDistance3D(p, c - 0.5 * length * axis, c + 0.5 * length * axis);
  Reference ref;
  ref.d = s - r;
  ref.kink_margin = std::min(std::abs(ref.d), ref.d < 0 ? s : kInf);
  return ref;
}

// ---- random shapes -----------------------------------------------------------------------------

/// Convex hull (Andrew's monotone chain), CCW, of random points in a disc of radius `radius`.
inline std::vector<Eigen::Vector2d> randomConvexPolygon(std::mt19937_64& rng, double radius) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> count(3, 14);
  for (;;) {
    std::vector<Eigen::Vector2d> pts;
    const int n = count(rng);
    while (static_cast<int>(pts.size()) < n) {
      const Eigen::Vector2d q(u(rng), u(rng));
      if (q.squaredNorm() <= 1.0) pts.push_back(radius * q);
    }
    std::sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) {
      return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
    });
    auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
      return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
    };
    std::vector<Eigen::Vector2d> hull(2 * pts.size());
    std::size_t k = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
      hull[k++] = pts[i];
    }
    for (std::size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
      while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i - 1]) <= 0) --k;
      hull[k++] = pts[i - 1];
    }
    hull.resize(k - 1);
    // Reject slivers: a reasonable area keeps the test about distances, not degeneracy.
    double area2 = 0.0;
    for (std::size_t i = 0; i < hull.size(); ++i) {
      const auto& a = hull[i];
      const auto& b = hull[(i + 1) % hull.size()];
      area2 += a.x() * b.y() - a.y() * b.x();
    }
    if (hull.size() >= 3 && area2 > 0.2 * radius * radius) return hull;
  }
}

/// A polygon obstacle from world vertices (CCW): reference point = vertex centroid.
inline Obstacle polygonObstacle(const std::vector<Eigen::Vector2d>& world) {
  Obstacle o;
  o.name = "polygon";
  o.shape.kind = ShapeKind::Polygon;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const auto& v : world) centroid += v;
  centroid /= static_cast<double>(world.size());
  for (const auto& v : world) o.shape.vertices.push_back(v - centroid);
  o.center = Vec3(centroid.x(), centroid.y(), 0.0);
  return o;
}

inline Obstacle circleObstacle(const Eigen::Vector2d& c, double r) {
  Obstacle o;
  o.name = "circle";
  o.shape.kind = ShapeKind::Circle;
  o.shape.radius = r;
  o.center = Vec3(c.x(), c.y(), 0.0);
  return o;
}

inline Obstacle box2DObstacle(const Eigen::Vector2d& c, double w, double h, double angle) {
  Obstacle o;
  o.name = "box";
  o.shape.kind = ShapeKind::Box2D;
  o.shape.size = Vec3(w, h, 0.0);
  o.center = Vec3(c.x(), c.y(), 0.0);
  o.rotation = rotZ(angle);
  return o;
}

inline Obstacle obstacle3D(ShapeKind kind, const Vec3& c, const Eigen::Matrix3d& R, double radius,
                           double length, const Vec3& size) {
  Obstacle o;
  o.name = "shape3d";
  o.shape.kind = kind;
  o.shape.radius = radius;
  o.shape.length = length;
  o.shape.size = size;
  o.center = c;
  o.rotation = R;
  return o;
}

}  // namespace posh::scene::testing
