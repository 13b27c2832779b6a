#pragma once
/// @file
/// Long routes (posh scene route, posh bench --family route): an outdoor route of about
/// `length` metres from start to goal, the kind of world a receding-horizon planner must cross
/// at a per-step cost that does not grow with the route.
///
/// The world is a band 30 m wide along x. The route is a polyline through a waypoint every
/// 25 m of x, its y drawn in [8, 22] m; start and goal are its ends. Trees (circles of radius
/// 0.4-1.2 m, about one per 60 m^2) stand everywhere except within 2 m of the route, so a
/// corridor at least 4 m wide stays free of static obstacles. People (circles of radius
/// 0.3-0.4 m, one per 12 m of route) walk along it at 0.5-1.4 m/s between two of its waypoints
/// and back, some in the robot's direction, some against it, so the robot meets them in the
/// corridor. Robot: radius 0.4 m, up to 1.5 m/s; horizon = route length / 0.75 m/s rounded up
/// to the 0.5 s step, noise 0.05 m. Deterministic in the seed; the scene passes validateScene,
/// and no person comes within 3 m of the start at t = 0.

#include <cstdint>

#include "posh/scene/Scene.h"

namespace posh::scene {

/// Shortest and longest route [m].
inline constexpr double kMinRouteLength = 20.0;
inline constexpr double kMaxRouteLength = 5000.0;
/// The length of `posh bench --family route` scenes [m].
inline constexpr double kFamilyRouteLength = 50.0;

/// Scene `route_<seed, two digits>_<length>m`.
/// @throws std::invalid_argument for a length outside [kMinRouteLength, kMaxRouteLength].
Scene generateRoute(std::uint64_t seed, double length);

}  // namespace posh::scene
