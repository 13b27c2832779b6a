#include "posh/scene/Scene.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace posh::scene {

const char* toString(ShapeKind kind) {
  switch (kind) {
    case ShapeKind::Circle:
      return "circle";
    case ShapeKind::Box2D:
      return "box";
    case ShapeKind::Polygon:
      return "polygon";
    case ShapeKind::Sphere:
      return "sphere";
    case ShapeKind::Box3D:
      return "box";
    case ShapeKind::Cylinder:
      return "cylinder";
    case ShapeKind::Capsule:
      return "capsule";
  }
  return "unknown";
}

const char* toString(MotionKind kind) {
  switch (kind) {
    case MotionKind::Static:
      return "static";
    case MotionKind::Bounce:
      return "bounce";
    case MotionKind::RandomAcceleration:
      return "random_acceleration";
    case MotionKind::Waypoints:
      return "waypoints";
    case MotionKind::Track:
      return "track";
  }
  return "unknown";
}

double Shape::boundingRadius() const {
  switch (kind) {
    case ShapeKind::Circle:
    case ShapeKind::Sphere:
      return radius;
    case ShapeKind::Box2D:
      return 0.5 * std::hypot(size.x(), size.y());
    case ShapeKind::Box3D:
      return 0.5 * size.norm();
    case ShapeKind::Cylinder:
      // Farthest points are on the rim of the end caps.
      return std::hypot(radius, 0.5 * length);
    case ShapeKind::Capsule:
      // Farthest points are the poles of the hemispherical caps.
      return 0.5 * length + radius;
    case ShapeKind::Polygon: {
      double r = 0.0;
      for (const auto& v : vertices) r = std::max(r, v.norm());
      return r;
    }
  }
  return 0.0;
}

bool Workspace::contains(const Vec3& p) const {
  for (int d = 0; d < dimension && d < 3; ++d) {
    // Written so that NaN compares as outside.
    if (!(p[d] >= lower[d] && p[d] <= upper[d])) return false;
  }
  return true;
}

int Horizon::layers() const {
  if (!(dt > 0.0) || !std::isfinite(duration / dt)) return 0;
  return static_cast<int>(std::lround(duration / dt));
}

std::size_t Scene::movingObstacleCount() const {
  return static_cast<std::size_t>(std::count_if(obstacles.begin(), obstacles.end(),
                                                [](const Obstacle& o) { return o.isMoving(); }));
}

namespace {

void writePoint(std::ostream& out, const Vec3& p, int dimension) {
  out << '(';
  for (int d = 0; d < dimension && d < 3; ++d) out << (d ? ", " : "") << p[d];
  out << ')';
}

}  // namespace

std::string describe(const Scene& scene) {
  std::ostringstream out;
  out.imbue(std::locale::classic());
  const std::size_t moving = scene.movingObstacleCount();
  const std::size_t total = scene.obstacles.size();
  out << scene.name << ": " << scene.dimension() << "D, " << total
      << (total == 1 ? " obstacle (" : " obstacles (") << (total - moving) << " static, " << moving
      << " moving), " << scene.horizon.layers() << " layers, dt " << scene.horizon.dt
      << " s, start ";
  writePoint(out, scene.start, scene.dimension());
  out << " goal ";
  writePoint(out, scene.goal, scene.dimension());
  return out.str();
}

}  // namespace posh::scene
