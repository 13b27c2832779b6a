#pragma once
/// @file
/// What a space-time search (graph::SpaceTimeSearch) may know of a scene's obstacles without
/// knowing their future: which never move and are always there, a bound on the speed of the
/// others, and when obstacles appear or vanish. The limit row of the benchmark and the
/// planners' own search (graph::SpaceTimeSeeder) read them from here.

#include <vector>

#include "posh/scene/Scene.h"

namespace posh::scene {

struct MotionHints {
  /// static_obstacles[i] != 0: obstacle i never moves and is always present; the map, index
  /// obstacles.size(), is static.
  std::vector<char> static_obstacles;
  double max_obstacle_speed = 0.0;                 ///< [m/s], over the moving obstacles
  std::vector<double> appear_times, vanish_times;  ///< [s]
};

/// The hints from the scene's obstacle specs (graph::SpaceTimeProblem's fields of those names).
MotionHints motionHints(const Scene& sc);

}  // namespace posh::scene
