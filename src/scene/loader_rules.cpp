#include "loader_rules.h"

#include <charconv>
#include <cmath>
#include <unordered_map>

#include "posh/scene/SceneLoader.h"
#include "posh/scene/Track.h"

namespace posh::scene::loader {

bool isValidName(const std::string& name) {
  if (name.empty()) return false;
  for (const char c : name) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

std::string formatNumber(double value) {
  char buffer[64];
  // std::to_chars without a format gives the shortest representation that round-trips.
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

double signedArea(const std::vector<Eigen::Vector2d>& v) {
  double twice = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const auto& a = v[i];
    const auto& b = v[(i + 1) % v.size()];
    twice += a.x() * b.y() - a.y() * b.x();
  }
  return 0.5 * twice;
}

std::string polygonProblem(const std::vector<Eigen::Vector2d>& v) {
  const std::size_t n = v.size();
  if (n < 3) return "a polygon needs at least 3 vertices, got " + std::to_string(n);
  if (n > kMaxVertices) {
    return "too many vertices (" + std::to_string(n) + ", limit " + std::to_string(kMaxVertices) +
           ")";
  }
  double scale = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!v[i].allFinite()) return "vertex " + std::to_string(i) + " is not finite";
    scale = std::max(scale, v[i].cwiseAbs().maxCoeff());
  }
  scale = std::max(scale, 1.0);
  for (std::size_t i = 0; i < n; ++i) {
    if ((v[(i + 1) % n] - v[i]).norm() <= 1e-12 * scale) {
      return "repeated vertex " + std::to_string((i + 1) % n) + " (same as vertex " +
             std::to_string(i) + ")";
    }
  }
  if (std::abs(signedArea(v)) <= 1e-12) return "degenerate polygon (zero area)";
  // Convex and simple <=> every turn has the same strict sign and the turns add up to exactly one
  // full revolution (a pentagram turns consistently but twice).
  int sign = 0;
  double turning = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d e1 = v[(i + 1) % n] - v[i];
    const Eigen::Vector2d e2 = v[(i + 2) % n] - v[(i + 1) % n];
    const double cross = e1.x() * e2.y() - e1.y() * e2.x();
    if (std::abs(cross) <= 1e-12 * e1.norm() * e2.norm()) {
      return "collinear consecutive vertices " + std::to_string(i) + ", " +
             std::to_string((i + 1) % n) + ", " + std::to_string((i + 2) % n);
    }
    const int s = cross > 0 ? 1 : -1;
    if (sign == 0) sign = s;
    if (s != sign) {
      return "polygon is not convex (turn direction changes at vertex " +
             std::to_string((i + 1) % n) + ")";
    }
    turning += std::atan2(cross, e1.dot(e2));
  }
  if (std::abs(std::abs(turning) - 2.0 * M_PI) > 1e-6) {
    return "polygon is self-intersecting (its boundary winds " +
           formatNumber(std::round(std::abs(turning) / (2.0 * M_PI))) + " times)";
  }
  return "";
}

namespace {

class Checker {
 public:
  Checker(const Scene& s, const std::string& file, const LineOf& line_of)
      : s_(s), file_(file), line_of_(line_of), dim_(s.workspace.dimension) {}

  void run();

 private:
  [[noreturn]] void fail(const std::string& field, const std::string& message) const {
    throw SceneError(file_, line_of_ ? line_of_(field) : 0, field, message);
  }
  void finite(const std::string& field, double x) const {
    if (!std::isfinite(x)) fail(field, "must be a finite number, got " + formatNumber(x));
  }
  void positive(const std::string& field, double x) const {
    finite(field, x);
    if (!(x > 0.0)) fail(field, "must be > 0, got " + formatNumber(x));
  }
  void nonNegative(const std::string& field, double x) const {
    finite(field, x);
    if (!(x >= 0.0)) fail(field, "must be >= 0, got " + formatNumber(x));
  }
  // Finite in the used components, and z = 0 in a 2D scene (the loader guarantees it; a scene
  // built in code might not).
  void vector(const std::string& field, const Vec3& v) const {
    for (int d = 0; d < 3; ++d) {
      if (d < dim_) {
        if (!std::isfinite(v[d])) {
          fail(field,
               "component " + std::to_string(d) + " must be finite, got " + formatNumber(v[d]));
        }
      } else if (v[d] != 0.0) {
        fail(field, "z must be 0 in a 2D scene, got " + formatNumber(v[d]));
      }
    }
  }
  std::string point(const Vec3& p) const {
    std::string out = "(";
    for (int d = 0; d < dim_; ++d) out += (d ? ", " : "") + formatNumber(p[d]);
    return out + ")";
  }
  void insideWorkspace(const std::string& field, const Vec3& p, const char* what) const {
    if (!s_.workspace.contains(p)) {
      fail(field, std::string(what) + " " + point(p) + " is outside the workspace " +
                      point(s_.workspace.lower) + " .. " + point(s_.workspace.upper));
    }
  }
  void obstacle(std::size_t i);
  void shape(const std::string& at, const Obstacle& o);
  void motion(const std::string& at, const Obstacle& o);

  const Scene& s_;
  const std::string& file_;
  const LineOf& line_of_;
  int dim_;
  std::unordered_map<std::string, std::size_t> names_;
};

void Checker::run() {
  if (!isValidName(s_.name)) fail("name", "must match [A-Za-z0-9_-]+, got '" + s_.name + "'");
  if (dim_ != 2 && dim_ != 3) {
    fail("workspace.dimension", "must be 2 or 3, got " + std::to_string(dim_));
  }
  vector("workspace.lower", s_.workspace.lower);
  vector("workspace.upper", s_.workspace.upper);
  for (int d = 0; d < dim_; ++d) {
    if (!(s_.workspace.lower[d] < s_.workspace.upper[d])) {
      fail("workspace.upper", "must exceed lower in every component (component " +
                                  std::to_string(d) + ": lower " +
                                  formatNumber(s_.workspace.lower[d]) + ", upper " +
                                  formatNumber(s_.workspace.upper[d]) + ")");
    }
  }
  positive("robot.radius", s_.robot.radius);
  positive("robot.max_speed", s_.robot.max_speed);
  vector("start", s_.start);
  insideWorkspace("start", s_.start, "start");
  vector("goal", s_.goal);
  insideWorkspace("goal", s_.goal, "goal");

  positive("horizon.duration", s_.horizon.duration);
  positive("horizon.dt", s_.horizon.dt);
  const double ratio = s_.horizon.duration / s_.horizon.dt;
  if (!std::isfinite(ratio) || ratio > kMaxLayers + 0.5) {
    fail("horizon.dt", "duration / dt = " + formatNumber(ratio) + " layers exceeds the limit " +
                           std::to_string(kMaxLayers));
  }
  if (std::abs(ratio - std::round(ratio)) > 1e-9 * std::max(1.0, ratio) ||
      std::round(ratio) < 1.0) {
    fail("horizon.dt", "must divide duration (" + formatNumber(s_.horizon.duration) + " / " +
                           formatNumber(s_.horizon.dt) + " = " + formatNumber(ratio) +
                           " is not a whole number of layers)");
  }
  nonNegative("noise.execution", s_.noise.execution);
  nonNegative("noise.localization", s_.noise.localization);

  if (s_.obstacles.size() > kMaxObstacles) {
    fail("obstacles", "too many obstacles (" + std::to_string(s_.obstacles.size()) + ", limit " +
                          std::to_string(kMaxObstacles) + ")");
  }
  for (std::size_t i = 0; i < s_.obstacles.size(); ++i) obstacle(i);
}

void Checker::obstacle(std::size_t i) {
  const Obstacle& o = s_.obstacles[i];
  const std::string at = "obstacles[" + std::to_string(i) + "]";
  if (!isValidName(o.name)) fail(at + ".name", "must match [A-Za-z0-9_-]+, got '" + o.name + "'");
  const auto [it, inserted] = names_.emplace(o.name, i);
  if (!inserted) {
    fail(at + ".name", "duplicate obstacle name '" + o.name + "' (also obstacles[" +
                           std::to_string(it->second) + "])");
  }
  if (o.shape.kind != ShapeKind::Polygon) vector(at + ".center", o.center);
  shape(at, o);
  motion(at + ".motion", o);
}

void Checker::shape(const std::string& at, const Obstacle& o) {
  const ShapeKind k = o.shape.kind;
  const bool planar = k == ShapeKind::Circle || k == ShapeKind::Box2D || k == ShapeKind::Polygon;
  if (planar != (dim_ == 2)) {
    fail(at + ".shape", std::string("shape '") + toString(k) + "' is not valid in a " +
                            std::to_string(dim_) + "D scene (" +
                            (dim_ == 2 ? "2D shapes: circle, box, polygon"
                                       : "3D shapes: sphere, box, cylinder, capsule") +
                            ")");
  }
  const Eigen::Matrix3d& r = o.rotation;
  if (!r.allFinite() || (r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > 1e-9 ||
      r.determinant() < 0.0) {
    fail(at, "rotation must be a proper rotation matrix");
  }
  if (dim_ == 2 &&
      (std::abs(r(2, 2) - 1.0) > 1e-9 || std::abs(r(0, 2)) > 1e-9 || std::abs(r(1, 2)) > 1e-9)) {
    fail(at, "rotation in a 2D scene must be about the z axis");
  }
  switch (k) {
    case ShapeKind::Circle:
    case ShapeKind::Sphere:
      positive(at + ".radius", o.shape.radius);
      break;
    case ShapeKind::Box2D:
    case ShapeKind::Box3D:
      for (int d = 0; d < dim_; ++d) {
        positive(at + ".size[" + std::to_string(d) + "]", o.shape.size[d]);
      }
      break;
    case ShapeKind::Cylinder:
    case ShapeKind::Capsule:
      positive(at + ".radius", o.shape.radius);
      positive(at + ".length", o.shape.length);
      break;
    case ShapeKind::Polygon: {
      const std::string problem = polygonProblem(o.shape.vertices);
      if (!problem.empty()) fail(at + ".vertices", problem);
      // Stored form (Scene.h): counter-clockwise around the vertex centroid.
      if (signedArea(o.shape.vertices) < 0.0) {
        fail(at + ".vertices", "polygon vertices must be stored counter-clockwise");
      }
      Eigen::Vector2d mean = Eigen::Vector2d::Zero();
      for (const auto& v : o.shape.vertices) mean += v;
      mean /= static_cast<double>(o.shape.vertices.size());
      if (mean.norm() > 1e-9 * std::max(1.0, o.shape.boundingRadius())) {
        fail(at + ".vertices", "polygon vertices must be relative to their centroid");
      }
      vector(at + ".center", o.center);
      break;
    }
  }
}

void Checker::motion(const std::string& at, const Obstacle& o) {
  const MotionSpec& m = o.motion;
  switch (m.kind) {
    case MotionKind::Static:
      return;
    case MotionKind::Bounce:
      vector(at + ".velocity", m.velocity);
      vector(at + ".lower", m.lower);
      vector(at + ".upper", m.upper);
      for (int d = 0; d < dim_; ++d) {
        const std::string c = "component " + std::to_string(d);
        if (!(m.lower[d] <= m.upper[d])) {
          fail(at + ".upper", "must be >= lower (" + c + ": lower " + formatNumber(m.lower[d]) +
                                  ", upper " + formatNumber(m.upper[d]) + ")");
        }
        if (!(o.center[d] >= m.lower[d] && o.center[d] <= m.upper[d])) {
          fail(at + ".lower", "the center must lie within [lower, upper] (" + c + ": center " +
                                  formatNumber(o.center[d]) + ", range [" +
                                  formatNumber(m.lower[d]) + ", " + formatNumber(m.upper[d]) +
                                  "])");
        }
        if (m.velocity[d] != 0.0 && !(m.lower[d] < m.upper[d])) {
          fail(at + ".velocity", c + " is nonzero but lower == upper leaves no room to move");
        }
      }
      return;
    case MotionKind::RandomAcceleration:
      vector(at + ".initial_velocity", m.initial_velocity);
      nonNegative(at + ".max_acceleration", m.max_acceleration);
      positive(at + ".max_speed", m.max_speed);
      if (m.initial_velocity.norm() > m.max_speed * (1.0 + 1e-12)) {
        fail(at + ".initial_velocity", "speed " + formatNumber(m.initial_velocity.norm()) +
                                           " exceeds max_speed " + formatNumber(m.max_speed));
      }
      // The point reflects off the workspace bounds, which is only meaningful from inside.
      insideWorkspace(at, o.center, "a random_acceleration obstacle's center");
      return;
    case MotionKind::Waypoints:
      if (m.points.empty()) fail(at + ".points", "needs at least 1 point");
      if (m.points.size() > kMaxWaypoints) {
        fail(at + ".points", "too many points (limit " + std::to_string(kMaxWaypoints) + ")");
      }
      for (std::size_t k = 0; k < m.points.size(); ++k) {
        vector(at + ".points[" + std::to_string(k) + "]", m.points[k]);
      }
      positive(at + ".speed", m.speed);
      return;
    case MotionKind::Track: {
      std::string field;
      const std::string problem = trackProblem(m, &field);
      if (!problem.empty()) fail(at + field, problem);
      return;
    }
  }
  fail(at + ".type", "unknown motion kind");
}

}  // namespace

void checkSceneRules(const Scene& scene, const std::string& file, const LineOf& line_of) {
  Checker(scene, file, line_of).run();
}

}  // namespace posh::scene::loader
