#include "posh/scene/SpaceTimeHints.h"

#include <algorithm>
#include <cmath>

#include "posh/scene/Track.h"

namespace posh::scene {

MotionHints motionHints(const Scene& sc) {
  MotionHints problem;
  // Static obstacles always present, and the map (index obstacles.size()), never move.
  problem.static_obstacles.assign(sc.obstacles.size() + 1, 1);
  for (std::size_t i = 0; i < sc.obstacles.size(); ++i) {
    const auto& motion = sc.obstacles[i].motion;
    const bool always = std::isinf(motion.present_from) && std::isinf(motion.present_until);
    problem.static_obstacles[i] = !sc.obstacles[i].isMoving() && always;
  }
  // What lets the search reuse a distance over nearby times: the fastest obstacle, and the
  // times at which obstacles appear or vanish.
  problem.max_obstacle_speed = 0.0;
  for (const auto& o : sc.obstacles) {
    const auto& motion = o.motion;
    double speed = 0.0;
    switch (motion.kind) {
      case scene::MotionKind::Static:
        break;
      case scene::MotionKind::Bounce:
        speed = motion.velocity.norm();
        break;
      case scene::MotionKind::RandomAcceleration:
        speed = std::max(motion.max_speed, motion.initial_velocity.norm());
        break;
      case scene::MotionKind::Waypoints:
        speed = motion.speed;
        break;
      case scene::MotionKind::Track:
        speed = scene::trackMaxSpeed(motion);
        break;
    }
    problem.max_obstacle_speed = std::max(problem.max_obstacle_speed, speed);
    if (std::isfinite(motion.present_from)) problem.appear_times.push_back(motion.present_from);
    if (std::isfinite(motion.present_until)) problem.vanish_times.push_back(motion.present_until);
  }
  return problem;
}

}  // namespace posh::scene
