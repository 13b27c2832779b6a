#pragma once
// Random scene families besides the forest (ForestGenerator.h), so that settings can be tuned
// and reported across scenes of different shapes (posh scene passage|crossing, posh bench
// --family):
//  - passage: one or two straight walls of random position and orientation across the
//    start-goal corridor, each with 1-3 gaps of random width, and one or two guards of random
//    speed patrolling along a wall over its gaps;
//  - crossing: obstacles that cross the start-goal corridor back and forth at random speeds and
//    angles (bouncing inside a band around the corridor).
// Deterministic in the seed; every generated scene passes validateScene, and no obstacle comes
// near the start or the goal at any time.

#include <cstdint>
#include <string>
#include <vector>

#include "posh/scene/Scene.h"

namespace posh::scene {

/// Scene `passage_<seed, two digits>`: 30 m x 30 m, start (15, 2), goal (15, 28), robot radius
/// 0.5 m at up to 3 m/s, horizon 20 s at dt 0.5 s, noise 0.05 m. Walls 0.8 m thick at
/// +-20 degrees, gaps 2.0-3.5 m wide, guards 2.0 m x 0.8 m boxes 2 m in front of (or behind) a
/// wall at 0.5-2.0 m/s.
Scene generatePassage(std::uint64_t seed);

/// Scene `crossing_<seed, two digits>`: 40 m x 40 m, start (20, 2), goal (20, 38), robot as in
/// the passage, horizon 24 s at dt 0.5 s. 6-12 circles (radius 0.6-1.5 m) and boxes (sides
/// 1-3 m) at 0.8-2.5 m/s, headings within 45 degrees of the x axis, bouncing in x in [8, 32] m
/// and in y within 6 m of their start (and >= 5 m from start and goal).
Scene generateCrossing(std::uint64_t seed);

/// "forest", "passage", "crossing", "route".
std::vector<std::string> sceneFamilies();
/// The family's scene for `seed` (forest: generateForest with default options; route:
/// generateRoute of kFamilyRouteLength, posh/scene/RouteGenerator.h).
/// @throws std::invalid_argument for an unknown family, naming the valid ones.
Scene generateFamilyScene(const std::string& family, std::uint64_t seed);

}  // namespace posh::scene
