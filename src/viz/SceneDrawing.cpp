#include "posh/viz/SceneDrawing.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "posh/viz/MapDrawing.h"

namespace posh::viz {

using Eigen::Vector2d;
using Eigen::Vector3d;
using scene::ShapeKind;

namespace {

double cross(const Vector2d& o, const Vector2d& a, const Vector2d& b) {
  return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
}

// Andrew's monotone chain; used to project 3D solids to the plane.
std::vector<Vector2d> convexHull(std::vector<Vector2d> pts) {
  std::sort(pts.begin(), pts.end(), [](const Vector2d& a, const Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (pts.size() < 3) return pts;
  std::vector<Vector2d> hull(2 * pts.size());
  std::size_t k = 0;
  for (const auto& p : pts) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p) <= 0) --k;
    hull[k++] = p;
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  hull.resize(k - 1);
  return hull;
}

std::vector<Vector3d> circlePoints(const Vector3d& c, const Eigen::Matrix3d& R, double r,
                                   double z) {
  std::vector<Vector3d> pts;
  for (int k = 0; k < 24; ++k) {
    const double a = 2.0 * M_PI * k / 24.0;
    pts.push_back(c + R * Vector3d(r * std::cos(a), r * std::sin(a), z));
  }
  return pts;
}

}  // namespace

Footprint footprint(const scene::Obstacle& o, const scene::ObstaclePose& pose) {
  Footprint f;
  const Vector3d& c = pose.translation;
  const Eigen::Matrix3d& R = pose.rotation;
  std::vector<Vector3d> solid;
  switch (o.shape.kind) {
    case ShapeKind::Circle:
    case ShapeKind::Sphere:
      f.is_disc = true;
      f.center = c.head<2>();
      f.radius = o.shape.radius;
      return f;
    case ShapeKind::Box2D:
    case ShapeKind::Box3D: {
      const Vector3d h = 0.5 * o.shape.size;
      for (int i = 0; i < 8; ++i) {
        solid.push_back(c + R * Vector3d((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(),
                                         (i & 4) ? h.z() : -h.z()));
      }
      break;
    }
    case ShapeKind::Polygon:
      for (const auto& v : o.shape.vertices) solid.push_back(c + R * Vector3d(v.x(), v.y(), 0));
      break;
    case ShapeKind::Cylinder: {
      const double half = 0.5 * o.shape.length;
      for (double z : {-half, half}) {
        auto ring = circlePoints(c, R, o.shape.radius, z);
        solid.insert(solid.end(), ring.begin(), ring.end());
      }
      break;
    }
    case ShapeKind::Capsule: {
      // The projection of a capsule is the hull of its two end spheres' outlines.
      const double half = 0.5 * o.shape.length;
      for (double z : {-half, half}) {
        const Vector3d end = c + R * Vector3d(0, 0, z);
        for (int k = 0; k < 24; ++k) {
          const double a = 2.0 * M_PI * k / 24.0;
          solid.push_back(end + o.shape.radius * Vector3d(std::cos(a), std::sin(a), 0));
        }
      }
      break;
    }
  }
  std::vector<Vector2d> flat;
  flat.reserve(solid.size());
  for (const auto& p : solid) flat.push_back(p.head<2>());
  f.polygon = convexHull(flat);
  f.center = c.head<2>();
  return f;
}

SvgCanvas makeCanvas(const scene::Scene& scene, double width_px) {
  return SvgCanvas(scene.workspace.lower.head<2>(), scene.workspace.upper.head<2>(), width_px);
}

void drawObstacle(SvgCanvas& canvas, const scene::Obstacle& o, const scene::ObstaclePose& pose,
                  const std::string& style) {
  const Footprint f = footprint(o, pose);
  if (f.is_disc)
    canvas.circle(f.center, f.radius, style);
  else
    canvas.polygon(f.polygon, style);
}

void drawScene(SvgCanvas& canvas, const scene::DynamicScene& dyn, double t,
               const SceneDrawingOptions& options) {
  const scene::Scene& s = dyn.scene();
  canvas.rect(s.workspace.lower.head<2>(), s.workspace.upper.head<2>(),
              "fill=\"#fbfbf8\" stroke=\"#333\" stroke-width=\"1.5\"");
  if (s.map) drawMap(canvas, *s.map);
  const double horizon = s.horizon.duration;
  for (std::size_t i = 0; i < s.obstacles.size(); ++i) {
    const auto& o = s.obstacles[i];
    if (!dyn.present(i, t)) continue;  // outside its presence interval
    if (o.isMoving() && options.motion_traces) {
      std::vector<Vector2d> trace;
      const int samples = 200;
      for (int k = 0; k <= samples; ++k) {
        trace.push_back(dyn.position(i, t + horizon * k / samples).head<2>());
      }
      canvas.polyline(trace, "stroke=\"#d08a2c\" stroke-width=\"1\" stroke-dasharray=\"3,3\"");
    }
    const std::string style = o.isMoving()
                                  ? "fill=\"#e8b06a\" stroke=\"#8a5a1c\" stroke-width=\"1\""
                                  : "fill=\"#9a9a9a\" stroke=\"#555\" stroke-width=\"1\"";
    drawObstacle(canvas, o, dyn.pose(i, t), style);
  }
  const double r = s.robot.radius;
  canvas.circle(s.start.head<2>(), r, "fill=\"#bbbbbb\" stroke=\"#333\" stroke-width=\"1\"");
  canvas.circle(s.goal.head<2>(), r, "fill=\"#6cc36c\" stroke=\"#2a7a2a\" stroke-width=\"1\"");
  if (options.labels) {
    canvas.text(s.start.head<2>() + Vector2d(r * 1.3, 0), "start", 12);
    canvas.text(s.goal.head<2>() + Vector2d(r * 1.3, 0), "goal", 12);
  }
  if (!options.title.empty()) {
    canvas.text({s.workspace.lower.x(), s.workspace.upper.y()}, options.title, 14);
  }
  std::ostringstream when;
  when << "t = " << t << " s";
  canvas.text({s.workspace.upper.x() - 0.12 * (s.workspace.upper.x() - s.workspace.lower.x()),
               s.workspace.upper.y()},
              when.str(), 12);
}

}  // namespace posh::viz
