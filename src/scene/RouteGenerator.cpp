#include "posh/scene/RouteGenerator.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "posh/scene/SceneLoader.h"
#include "posh/util/Random.h"

namespace posh::scene {

namespace {

constexpr double kWidth = 30.0;            // band width [m]
constexpr double kMargin = 5.0;            // x of the start, and beyond the goal [m]
constexpr double kWaypointSpacing = 25.0;  // in x [m]
constexpr double kCorridor = 2.0;          // trees keep this far from the route [m]
constexpr double kTreeArea = 60.0;         // band area per tree [m^2]
constexpr double kPersonSpacing = 12.0;    // route length per person [m]
constexpr double kRobotSpeed = 1.5;        // [m/s]
constexpr double kPlannedSpeed = 0.75;     // route length / horizon [m/s]

double centimetres(double v) {
  return std::round(v * 100.0) / 100.0;
}

// Distance from p to the segment [a, b] (2D).
double segmentDistance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double s = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0);
  return (p - (a + s * ab)).norm();
}

double routeDistance(const Vec3& p, const std::vector<Vec3>& route) {
  double d = 1e300;
  for (std::size_t i = 0; i + 1 < route.size(); ++i) {
    d = std::min(d, segmentDistance(p, route[i], route[i + 1]));
  }
  return d;
}

Obstacle circle(const std::string& name, double radius, const Vec3& centre) {
  Obstacle o;
  o.name = name;
  o.shape.kind = ShapeKind::Circle;
  o.shape.radius = radius;
  o.center = centre;
  return o;
}

}  // namespace

Scene generateRoute(std::uint64_t seed, double length) {
  if (!(length >= kMinRouteLength && length <= kMaxRouteLength)) {
    throw std::invalid_argument("route length must be in [" + std::to_string(kMinRouteLength) +
                                ", " + std::to_string(kMaxRouteLength) + "] m, not " +
                                std::to_string(length));
  }
  util::Rng rng(util::mixSeed(seed, 0x2007E));
  Scene s;
  char name[64];
  std::snprintf(name, sizeof name, "route_%02llu_%.0fm", static_cast<unsigned long long>(seed),
                length);
  s.name = name;
  s.seed = seed;
  s.workspace.dimension = 2;
  s.workspace.lower = Vec3::Zero();
  s.workspace.upper = Vec3(centimetres(length + 2.0 * kMargin), kWidth, 0.0);
  s.robot.radius = 0.4;
  s.robot.max_speed = kRobotSpeed;
  s.noise.execution = 0.05;
  s.noise.localization = 0.05;
  s.horizon.dt = 0.5;
  s.horizon.duration = std::ceil(length / kPlannedSpeed / s.horizon.dt) * s.horizon.dt;

  // The route: waypoints every kWaypointSpacing in x, y drawn in [8, 22] m; the first and last
  // at the start and the goal, so their x distance is `length`.
  const int segments = std::max(1, static_cast<int>(std::ceil(length / kWaypointSpacing)));
  std::vector<Vec3> route;
  for (int k = 0; k <= segments; ++k) {
    const double x = kMargin + length * k / segments;
    route.emplace_back(centimetres(x), centimetres(rng.uniform(8.0, 22.0)), 0.0);
  }
  s.start = route.front();
  s.goal = route.back();

  // Trees off the corridor.
  const double area = (s.workspace.upper.x()) * kWidth;
  const int trees = static_cast<int>(area / kTreeArea);
  for (int k = 0; k < trees; ++k) {
    const double r = centimetres(rng.uniform(0.4, 1.2));
    const Vec3 c(centimetres(rng.uniform(r, s.workspace.upper.x() - r)),
                 centimetres(rng.uniform(r, kWidth - r)), 0.0);
    if (routeDistance(c, route) < kCorridor + r) continue;
    if ((c - s.start).norm() < 3.0 + r || (c - s.goal).norm() < 3.0 + r) continue;
    s.obstacles.push_back(circle("tree_" + std::to_string(s.obstacles.size()), r, c));
  }

  // People walking along the route between two of its waypoints and back.
  const int people = std::max(1, static_cast<int>(length / kPersonSpacing));
  for (int k = 0; k < people; ++k) {
    const double r = centimetres(rng.uniform(0.3, 0.4));
    const int leg = std::min(segments - 1, static_cast<int>(rng.uniform(0.0, segments)));
    const Vec3 lateral(0.0, rng.uniform(-1.0, 1.0), 0.0);  // within the corridor
    Vec3 a = route[leg] + lateral, b = route[leg + 1] + lateral;
    if (rng.uniform() < 0.5) std::swap(a, b);  // against the robot's direction
    // Starts somewhere along its leg, not on top of the robot.
    const Vec3 p = a + rng.uniform(0.0, 1.0) * (b - a);
    if ((p - s.start).norm() < 3.0) continue;
    Obstacle o =
        circle("person_" + std::to_string(k), r, Vec3(centimetres(p.x()), centimetres(p.y()), 0.0));
    o.motion.kind = MotionKind::Waypoints;
    o.motion.speed = centimetres(rng.uniform(0.5, 1.4));
    o.motion.points = {Vec3(centimetres(b.x()), centimetres(b.y()), 0.0),
                       Vec3(centimetres(a.x()), centimetres(a.y()), 0.0)};
    s.obstacles.push_back(o);
  }
  validateScene(s);
  return s;
}

}  // namespace posh::scene
