#pragma once
// Random "dynamic forest" scenes (docs/design.md §9): circles and boxes in bounded
// random-acceleration motion between a start and a goal near the middles of opposite sides.

#include <cstdint>

#include "posh/scene/Scene.h"

namespace posh::scene {

struct ForestOptions {
  std::uint64_t seed = 1;          ///< layout seed; also the scene's motion seed
  int obstacles = 0;               ///< 0: drawn uniformly from [15, 30]
  double size = 50.0;              ///< square workspace side [m]
  double min_obstacle_size = 2.0;  ///< diameter / side length range [m]
  double max_obstacle_size = 5.0;
  double max_speed = 1.0;            ///< obstacle speed bound [m/s]
  double max_acceleration = 0.5;     ///< obstacle acceleration bound [m/s^2]
  double keep_out = 5.0;             ///< no obstacle surface closer to start or goal at t = 0 [m]
  double robot_radius = 1.0;         ///< [m]
  double robot_max_speed = 3.0;      ///< [m/s]
  double duration = 30.0;            ///< horizon [s]
  double dt = 0.5;                   ///< control period [s]
  double execution_noise = 0.1;      ///< [m]
  double localization_noise = 0.05;  ///< [m]
};

/// Builds a forest scene named `forest_<seed, two digits>`; deterministic in the options.
/// Obstacles do not overlap each other at t = 0. Throws std::invalid_argument for options that
/// cannot be satisfied (e.g. too many obstacles for the area).
Scene generateForest(const ForestOptions& options);

}  // namespace posh::scene
