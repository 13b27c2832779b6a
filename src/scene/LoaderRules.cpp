#include "LoaderRules.h"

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

std::string clip(const std::string& text, std::size_t max_chars) {
  if (text.size() <= max_chars) return text;
  return text.substr(0, max_chars) + "... (" + std::to_string(text.size()) + " bytes)";
}

std::string formatNumber(double value) {
  char buffer[64];
  // std::to_chars without a format gives the shortest representation that round-trips.
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

// "-1.6e308" instead of to_chars' "-1.6e+308".
std::string numberText(double value) {
  std::string text = formatNumber(value);
  const std::size_t e = text.find('e');
  if (e == std::string::npos || e + 1 >= text.size()) return text;
  std::size_t digits = e + 1;
  const bool negative = text[digits] == '-';
  if (text[digits] == '+' || negative) ++digits;
  while (digits + 1 < text.size() && text[digits] == '0') ++digits;
  return text.substr(0, e + 1) + (negative ? "-" : "") + text.substr(digits);
}

std::string coordinateProblem(int component, double value) {
  if (!std::isfinite(value)) {
    return "component " + std::to_string(component) + " must be finite, got " + formatNumber(value);
  }
  if (std::abs(value) > limits::kMaxCoordinate) {
    return "component " + std::to_string(component) + " is outside the scene range [-" +
           numberText(limits::kMaxCoordinate) + ", " + numberText(limits::kMaxCoordinate) +
           "] m, got " + numberText(value);
  }
  return "";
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
  // (lo, hi] or [lo, hi] with the unit, for the range of SceneLimits.h.
  void within(const std::string& field, double x, double lo, bool lo_open, double hi,
              const char* unit) const {
    finite(field, x);
    if ((lo_open ? !(x > lo) : !(x >= lo)) || !(x <= hi)) {
      fail(field, std::string("must be in ") + (lo_open ? "(" : "[") + numberText(lo) + ", " +
                      numberText(hi) + "] " + unit + ", got " + numberText(x));
    }
  }
  void size(const std::string& field, double x) const {
    positive(field, x);
    within(field, x, 0.0, true, limits::kMaxSize, "m");
  }
  void speed(const std::string& field, double x) const {
    within(field, x, 0.0, false, limits::kMaxSpeed, "m/s");
  }
  // z = 0 in a 2D scene (the loader guarantees it; a scene built in code might not).
  void planar(const std::string& field, const Vec3& v) const {
    for (int d = dim_; d < 3; ++d) {
      if (v[d] != 0.0) fail(field, "z must be 0 in a 2D scene, got " + formatNumber(v[d]));
    }
  }
  // A position: every used component finite and within the scene range.
  void position(const std::string& field, const Vec3& v) const {
    for (int d = 0; d < dim_; ++d) {
      const std::string problem = coordinateProblem(d, v[d]);
      if (!problem.empty()) fail(field, problem);
    }
    planar(field, v);
  }
  // A velocity: finite, norm at most the scene's speed limit.
  void velocity(const std::string& field, const Vec3& v) const {
    for (int d = 0; d < dim_; ++d) {
      if (!std::isfinite(v[d])) {
        fail(field,
             "component " + std::to_string(d) + " must be finite, got " + formatNumber(v[d]));
      }
    }
    planar(field, v);
    const double norm = v.head(dim_).norm();
    if (!(norm <= limits::kMaxSpeed)) {
      fail(field, "speed " + numberText(norm) + " m/s exceeds the scene limit " +
                      numberText(limits::kMaxSpeed) + " m/s");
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
  position("workspace.lower", s_.workspace.lower);
  position("workspace.upper", s_.workspace.upper);
  for (int d = 0; d < dim_; ++d) {
    if (!(s_.workspace.lower[d] < s_.workspace.upper[d])) {
      fail("workspace.upper", "must exceed lower in every component (component " +
                                  std::to_string(d) + ": lower " +
                                  formatNumber(s_.workspace.lower[d]) + ", upper " +
                                  formatNumber(s_.workspace.upper[d]) + ")");
    }
  }
  size("robot.radius", s_.robot.radius);
  within("robot.max_speed", s_.robot.max_speed, util::kMinRobotSpeed, false, limits::kMaxSpeed,
         "m/s");
  position("start", s_.start);
  insideWorkspace("start", s_.start, "start");
  position("goal", s_.goal);
  insideWorkspace("goal", s_.goal, "goal");

  positive("horizon.duration", s_.horizon.duration);
  within("horizon.duration", s_.horizon.duration, 0.0, true, limits::kMaxDuration, "s");
  positive("horizon.dt", s_.horizon.dt);
  within("horizon.dt", s_.horizon.dt, limits::kMinDt, false, limits::kMaxDt, "s");
  const double ratio = s_.horizon.duration / s_.horizon.dt;
  if (!std::isfinite(ratio) || ratio > kMaxLayers + 0.5) {
    fail("horizon.dt", "duration / dt = " + numberText(ratio) + " layers exceeds the limit " +
                           std::to_string(kMaxLayers) +
                           " (the most support states of a trajectory graph)");
  }
  if (std::abs(ratio - std::round(ratio)) > 1e-9 * std::max(1.0, ratio) ||
      std::round(ratio) < 1.0) {
    fail("horizon.dt", "must divide duration (" + formatNumber(s_.horizon.duration) + " / " +
                           formatNumber(s_.horizon.dt) + " = " + formatNumber(ratio) +
                           " is not a whole number of layers)");
  }
  nonNegative("noise.execution", s_.noise.execution);
  nonNegative("noise.localization", s_.noise.localization);
  within("noise.execution", s_.noise.execution, 0.0, false, limits::kMaxSize, "m");
  within("noise.localization", s_.noise.localization, 0.0, false, limits::kMaxSize, "m");

  if (s_.obstacles.size() > kMaxObstacles) {
    fail("obstacles", "too many obstacles (" + std::to_string(s_.obstacles.size()) + ", limit " +
                          std::to_string(kMaxObstacles) + ")");
  }
  for (std::size_t i = 0; i < s_.obstacles.size(); ++i) obstacle(i);
}

void Checker::obstacle(std::size_t i) {
  const Obstacle& o = s_.obstacles[i];
  const std::string at = "obstacles[" + std::to_string(i) + "]";
  if (!isValidName(o.name))
    fail(at + ".name", "must match [A-Za-z0-9_-]+, got '" + clip(o.name) + "'");
  const auto [it, inserted] = names_.emplace(o.name, i);
  if (!inserted) {
    fail(at + ".name", "duplicate obstacle name '" + clip(o.name) + "' (also obstacles[" +
                           std::to_string(it->second) + "])");
  }
  if (o.shape.kind != ShapeKind::Polygon) position(at + ".center", o.center);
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
      size(at + ".radius", o.shape.radius);
      break;
    case ShapeKind::Box2D:
    case ShapeKind::Box3D:
      for (int d = 0; d < dim_; ++d) {
        size(at + ".size[" + std::to_string(d) + "]", o.shape.size[d]);
      }
      break;
    case ShapeKind::Cylinder:
    case ShapeKind::Capsule:
      size(at + ".radius", o.shape.radius);
      size(at + ".length", o.shape.length);
      break;
    case ShapeKind::Polygon: {
      position(at + ".center", o.center);
      for (std::size_t k = 0; k < o.shape.vertices.size(); ++k) {
        const Eigen::Vector2d& v = o.shape.vertices[k];
        position(at + ".vertices[" + std::to_string(k) + "]", o.center + Vec3(v.x(), v.y(), 0.0));
      }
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
      velocity(at + ".velocity", m.velocity);
      position(at + ".lower", m.lower);
      position(at + ".upper", m.upper);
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
      velocity(at + ".initial_velocity", m.initial_velocity);
      nonNegative(at + ".max_acceleration", m.max_acceleration);
      within(at + ".max_acceleration", m.max_acceleration, 0.0, false, limits::kMaxAcceleration,
             "m/s^2");
      positive(at + ".max_speed", m.max_speed);
      speed(at + ".max_speed", m.max_speed);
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
        position(at + ".points[" + std::to_string(k) + "]", m.points[k]);
      }
      positive(at + ".speed", m.speed);
      speed(at + ".speed", m.speed);
      return;
    case MotionKind::Track: {
      std::string field;
      const std::string problem = trackProblem(m, &field);
      if (!problem.empty()) fail(at + field, problem);
      if (m.times.size() > kMaxWaypoints) {
        fail(at + ".times", "too many samples (limit " + std::to_string(kMaxWaypoints) + ")");
      }
      for (std::size_t k = 0; k < m.times.size(); ++k) {
        const std::string index = "[" + std::to_string(k) + "]";
        within(at + ".times" + index, m.times[k], -limits::kMaxTrackTime, false,
               limits::kMaxTrackTime, "s");
        position(at + ".points" + index, m.points[k]);
        if (k == 0) continue;
        // Finite and bounded, as every other speed: prediction extrapolates these velocities.
        const double v =
            (m.points[k] - m.points[k - 1]).head(dim_).norm() / (m.times[k] - m.times[k - 1]);
        if (!(v <= limits::kMaxSpeed)) {
          fail(at + ".points" + index, "speed " + numberText(v) + " m/s from points[" +
                                           std::to_string(k - 1) + "] exceeds the scene limit " +
                                           numberText(limits::kMaxSpeed) + " m/s");
        }
      }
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
