#include "posh/scene/ForestGenerator.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "posh/util/Random.h"

namespace posh::scene {

namespace {
// Committed scene files stay readable: centimetres and milliradians are plenty.
// Dividing by the integer scale gives the double nearest to the decimal (29.58, not
// 29.580000000000002), so the files print short.
double roundTo(double v, double step) {
  const double scale = std::round(1.0 / step);
  return std::round(v * scale) / scale;
}
}  // namespace

Scene generateForest(const ForestOptions& opt) {
  if (opt.obstacles < 0 || opt.obstacles > 200) {
    throw std::invalid_argument("forest: --obstacles must be in [0, 200]");
  }
  util::Rng rng(util::mixSeed(opt.seed, 0xF0E5));
  Scene s;
  char name[32];
  std::snprintf(name, sizeof name, "forest_%02llu", static_cast<unsigned long long>(opt.seed));
  s.name = name;
  s.workspace.dimension = 2;
  s.workspace.lower = Vec3::Zero();
  s.workspace.upper = Vec3(opt.size, opt.size, 0.0);
  s.robot.radius = opt.robot_radius;
  s.robot.max_speed = opt.robot_max_speed;
  s.start = Vec3(0.5 * opt.size, 3.0, 0.0);
  s.goal = Vec3(0.5 * opt.size, opt.size - 3.0, 0.0);
  s.horizon.duration = opt.duration;
  s.horizon.dt = opt.dt;
  s.noise.execution = opt.execution_noise;
  s.noise.localization = opt.localization_noise;
  s.seed = opt.seed;

  const int count = opt.obstacles > 0 ? opt.obstacles : static_cast<int>(rng.integer(15, 30));
  const int max_attempts = 20000;
  int attempts = 0;
  while (static_cast<int>(s.obstacles.size()) < count) {
    if (++attempts > max_attempts) {
      throw std::invalid_argument("forest: cannot place " + std::to_string(count) +
                                  " obstacles without overlap; use fewer");
    }
    Obstacle o;
    const bool circle = rng.uniform() < 0.5;
    const double extent = roundTo(rng.uniform(opt.min_obstacle_size, opt.max_obstacle_size), 0.01);
    if (circle) {
      o.shape.kind = ShapeKind::Circle;
      o.shape.radius = 0.5 * extent;
    } else {
      o.shape.kind = ShapeKind::Box2D;
      o.shape.size =
          Vec3(extent, roundTo(rng.uniform(opt.min_obstacle_size, opt.max_obstacle_size), 0.01), 0);
      const double angle = roundTo(rng.uniform(-M_PI / 2, M_PI / 2), 0.001);
      o.rotation = Eigen::AngleAxisd(angle, Vec3::UnitZ()).toRotationMatrix();
    }
    const double r = o.shape.boundingRadius();
    o.center = Vec3(roundTo(rng.uniform(r, opt.size - r), 0.01),
                    roundTo(rng.uniform(r, opt.size - r), 0.01), 0.0);
    if ((o.center - s.start).norm() - r < opt.keep_out ||
        (o.center - s.goal).norm() - r < opt.keep_out) {
      continue;
    }
    bool overlaps = false;
    for (const auto& other : s.obstacles) {
      // Bounding discs at least 0.5 m apart: no overlap at t = 0.
      if ((other.center - o.center).norm() < r + other.shape.boundingRadius() + 0.5) {
        overlaps = true;
        break;
      }
    }
    if (overlaps) continue;
    o.motion.kind = MotionKind::RandomAcceleration;
    const double speed = rng.uniform(0.0, opt.max_speed);
    const double heading = rng.uniform(0.0, 2.0 * M_PI);
    // Rounded towards zero so the speed stays within max_speed.
    o.motion.initial_velocity = Vec3(std::trunc(speed * std::cos(heading) * 1000.0) / 1000.0,
                                     std::trunc(speed * std::sin(heading) * 1000.0) / 1000.0, 0.0);
    o.motion.max_acceleration = opt.max_acceleration;
    o.motion.max_speed = opt.max_speed;
    char oname[32];
    std::snprintf(oname, sizeof oname, "%s_%02zu", circle ? "tree" : "rock", s.obstacles.size());
    o.name = oname;
    s.obstacles.push_back(o);
  }
  return s;
}

}  // namespace posh::scene
