#include "posh/scene/SceneFamilies.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "posh/scene/ForestGenerator.h"
#include "posh/scene/RouteGenerator.h"
#include "posh/util/Random.h"

namespace posh::scene {

namespace {

// Scene files stay readable: centimetres and milliradians (as the forest generator).
double roundTo(double v, double step) {
  const double scale = std::round(1.0 / step);
  return std::round(v * scale) / scale;
}

std::string familyName(const char* family, std::uint64_t seed) {
  char name[48];
  std::snprintf(name, sizeof name, "%s_%02llu", family, static_cast<unsigned long long>(seed));
  return name;
}

Scene baseScene(const std::string& name, double size, double duration, std::uint64_t seed) {
  Scene s;
  s.name = name;
  s.workspace.dimension = 2;
  s.workspace.lower = Vec3::Zero();
  s.workspace.upper = Vec3(size, size, 0.0);
  s.robot.radius = 0.5;
  s.robot.max_speed = 3.0;
  s.start = Vec3(0.5 * size, 2.0, 0.0);
  s.goal = Vec3(0.5 * size, size - 2.0, 0.0);
  s.horizon.duration = duration;
  s.horizon.dt = 0.5;
  s.noise.execution = 0.05;
  s.noise.localization = 0.05;
  s.seed = seed;
  return s;
}

Eigen::Matrix3d rotationZ(double angle) {
  return Eigen::AngleAxisd(angle, Vec3::UnitZ()).toRotationMatrix();
}

Vec3 rounded(const Vec3& p) {
  return Vec3(roundTo(p.x(), 0.01), roundTo(p.y(), 0.01), 0.0);
}

}  // namespace

Scene generatePassage(std::uint64_t seed) {
  util::Rng rng(util::mixSeed(seed, 0x9A55));
  Scene s = baseScene(familyName("passage", seed), 30.0, 20.0, seed);
  constexpr double kHalfLength = 24.0;  // walls reach past the workspace at any angle [m]
  constexpr double kThickness = 0.8;
  constexpr double kGuardOffset = 2.0;  // guard lane centre from the wall centre line [m]
  const int walls = rng.uniform() < 0.35 ? 2 : 1;
  const int guards = rng.uniform() < 0.5 ? 2 : 1;
  int guard_index = 0;
  for (int w = 0; w < walls; ++w) {
    const double y = walls == 1 ? rng.uniform(11.0, 19.0)
                                : (w == 0 ? rng.uniform(8.0, 12.0) : rng.uniform(18.0, 22.0));
    const double angle = roundTo(rng.uniform(-0.35, 0.35), 0.001);
    const Vec3 centre(roundTo(15.0 + rng.uniform(-3.0, 3.0), 0.01), roundTo(y, 0.01), 0.0);
    const Vec3 u(std::cos(angle), std::sin(angle), 0.0);
    const Vec3 normal(-u.y(), u.x(), 0.0);
    // 1-3 gaps along the wall (arc coordinate s from the centre), at least 2 m of wall apart.
    const int gaps = static_cast<int>(rng.integer(1, 3));
    std::vector<std::pair<double, double>> gap;  // (s, width)
    for (int attempt = 0; static_cast<int>(gap.size()) < gaps && attempt < 1000; ++attempt) {
      const double width = roundTo(rng.uniform(2.0, 3.5), 0.01);
      const double at = roundTo(rng.uniform(-9.0, 9.0), 0.01);
      bool apart = true;
      for (const auto& [s2, w2] : gap)
        apart = apart && std::abs(at - s2) >= 0.5 * (width + w2) + 2.0;
      if (apart) gap.emplace_back(at, width);
    }
    std::sort(gap.begin(), gap.end());
    // Wall pieces between the gaps.
    double from = -kHalfLength;
    int piece = 0;
    auto addPiece = [&](double a, double b) {
      if (!(b - a > 0.2)) return;
      Obstacle o;
      o.name = "wall" + std::to_string(w) + "_" + std::to_string(piece++);
      o.shape.kind = ShapeKind::Box2D;
      o.shape.size = Vec3(roundTo(b - a, 0.01), kThickness, 0.0);
      o.rotation = rotationZ(angle);
      o.center = rounded(centre + u * (0.5 * (a + b)));
      s.obstacles.push_back(o);
    };
    for (const auto& [at, width] : gap) {
      addPiece(from, at - 0.5 * width);
      from = at + 0.5 * width;
    }
    addPiece(from, kHalfLength);
    // Guards: one per wall, and with one wall and two guards, one on each side of it.
    const int here = walls == 2 ? 1 : guards;
    for (int g = 0; g < here && guard_index < guards; ++g, ++guard_index) {
      const double side = (here == 2 ? (g == 0 ? -1.0 : 1.0) : (rng.uniform() < 0.5 ? -1.0 : 1.0));
      const double lo = gap.front().first - 0.5 * gap.front().second - 3.0;
      const double hi = gap.back().first + 0.5 * gap.back().second + 3.0;
      const double phase = rng.uniform(lo, hi);
      const Vec3 lane = centre + side * kGuardOffset * normal;
      Obstacle o;
      o.name = "guard" + std::to_string(guard_index);
      o.shape.kind = ShapeKind::Box2D;
      o.shape.size = Vec3(2.0, 0.8, 0.0);
      o.rotation = rotationZ(angle);
      o.center = rounded(lane + u * phase);
      o.motion.kind = MotionKind::Waypoints;
      // Loop centre -> hi -> lo -> centre: a patrol over the gaps starting at a random phase.
      o.motion.points = {rounded(lane + u * hi), rounded(lane + u * lo)};
      o.motion.speed = roundTo(rng.uniform(0.5, 2.0), 0.01);
      s.obstacles.push_back(o);
    }
  }
  return s;
}

Scene generateCrossing(std::uint64_t seed) {
  util::Rng rng(util::mixSeed(seed, 0xC2055));
  Scene s = baseScene(familyName("crossing", seed), 40.0, 24.0, seed);
  const int count = static_cast<int>(rng.integer(6, 12));
  for (int attempt = 0; static_cast<int>(s.obstacles.size()) < count; ++attempt) {
    if (attempt > 20000) throw std::logic_error("crossing: cannot place the obstacles");
    Obstacle o;
    const bool circle = rng.uniform() < 0.5;
    if (circle) {
      o.shape.kind = ShapeKind::Circle;
      o.shape.radius = roundTo(rng.uniform(0.6, 1.5), 0.01);
    } else {
      o.shape.kind = ShapeKind::Box2D;
      o.shape.size =
          Vec3(roundTo(rng.uniform(1.0, 3.0), 0.01), roundTo(rng.uniform(1.0, 3.0), 0.01), 0.0);
      o.rotation = rotationZ(roundTo(rng.uniform(-M_PI / 2, M_PI / 2), 0.001));
    }
    const double r = o.shape.boundingRadius();
    const double y = roundTo(rng.uniform(10.0, 30.0), 0.01);
    const double x = roundTo(rng.uniform(8.0 + r, 32.0 - r), 0.01);
    o.center = Vec3(x, y, 0.0);
    bool overlaps = false;
    for (const auto& other : s.obstacles) {
      overlaps =
          overlaps || (other.center - o.center).norm() < r + other.shape.boundingRadius() + 0.5;
    }
    if (overlaps) continue;
    const double speed = rng.uniform(0.8, 2.5);
    const double heading = rng.uniform(-M_PI / 4, M_PI / 4) + (rng.uniform() < 0.5 ? M_PI : 0.0);
    o.motion.kind = MotionKind::Bounce;
    o.motion.velocity = Vec3(roundTo(speed * std::cos(heading), 0.01),
                             roundTo(speed * std::sin(heading), 0.01), 0.0);
    // The band keeps every surface >= 5 m from start (y = 2) and goal (y = 38).
    o.motion.lower = Vec3(8.0 + r, std::max(7.0 + r, y - 6.0), 0.0);
    o.motion.upper = Vec3(32.0 - r, std::min(33.0 - r, y + 6.0), 0.0);
    if (!(o.motion.lower.y() < o.center.y() && o.center.y() < o.motion.upper.y())) continue;
    o.name = (circle ? "disc_" : "block_") + std::to_string(s.obstacles.size());
    s.obstacles.push_back(o);
  }
  return s;
}

std::vector<std::string> sceneFamilies() {
  return {"forest", "passage", "crossing", "route"};
}

Scene generateFamilyScene(const std::string& family, std::uint64_t seed) {
  if (family == "forest") {
    ForestOptions options;
    options.seed = seed;
    return generateForest(options);
  }
  if (family == "passage") return generatePassage(seed);
  if (family == "crossing") return generateCrossing(seed);
  if (family == "route") return generateRoute(seed, kFamilyRouteLength);
  std::string valid;
  for (const auto& f : sceneFamilies()) valid += (valid.empty() ? "" : ", ") + f;
  throw std::invalid_argument("unknown scene family '" + family + "'; valid: " + valid);
}

}  // namespace posh::scene
