#pragma once
// The numeric range of a scene: the one place where it is defined. loadScene(), parseScene()
// and validateScene() reject anything outside it with the file, line and field. The range keeps
// every derived quantity finite and well conditioned in double precision: squared distances
// (<= 1e13 m^2), GP prior covariances (dt^3 over [1e-9, 1e12] s^3) and distance-grid cell
// counts, so no planner ever sees an overflow or a NaN from a scene that loaded.
//
//   coordinates  |x| <= 1e6 m          workspace bounds, start, goal, obstacle centres, polygon
//                                      vertices, bounce limits, waypoints
//   sizes        (0, 1e6] m            robot radius, obstacle radius / size / length
//   noise        [0, 1e6] m            execution and localization standard deviations
//   speeds       <= 1e4 m/s            robot max_speed (and >= util::kMinRobotSpeed, 1e-3),
//                                      bounce velocity and initial_velocity (norm), motion
//                                      max_speed and speed
//   acceleration [0, 1e6] m/s^2        random_acceleration max_acceleration
//   time         horizon.dt in [1e-3, 1e4] s, horizon.duration <= 1e6 s
//   layers       duration / dt in [1, util::kMaxSupportStates] (10000), a whole number
//   counts       at most 100000 obstacles, 100000 polygon vertices, 100000 waypoints or track
//                samples
//   maps         resolution in [1e-4, 1e6] m per cell, at most 32768 cells a side and 4194304
//                (2^22) cells; the origin (x, y) and every corner of the map within the
//                coordinate range
//   tracks       sample times in [-1e6, 1e6] s, points within the coordinate range, speed
//                between consecutive samples <= 1e4 m/s
//
// Angles (angle, rpy) only need to be finite: they are stored as a rotation matrix.
//
// The parser itself (SceneLoader.cpp's pre-scan, before yaml-cpp sees the text) refuses a scene
// file larger than kMaxSceneFileBytes and flow or block nesting deeper than kMaxSceneNesting:
// yaml-cpp parses recursively, and these bound its stack depth and the loader's memory whatever
// the input.

#include <cstddef>

#include "posh/util/Limits.h"

namespace posh::scene::limits {

constexpr double kMaxCoordinate = 1e6;         ///< |component| of any position [m]
constexpr double kMaxSize = 1e6;               ///< radii, box sides, lengths, noise [m]
constexpr double kMaxSpeed = util::kMaxSpeed;  ///< any speed or velocity norm [m/s]
constexpr double kMaxAcceleration = 1e6;       ///< [m/s^2]
constexpr double kMinDt = 1e-3;                ///< horizon.dt [s]
constexpr double kMaxDt = 1e4;                 ///< horizon.dt [s]
constexpr double kMaxDuration = 1e6;           ///< horizon.duration [s]
constexpr int kMaxLayers = util::kMaxSupportStates;
constexpr std::size_t kMaxObstacles = 100000;
constexpr std::size_t kMaxVertices = 100000;
constexpr std::size_t kMaxWaypoints = 100000;               ///< also track samples
constexpr double kMinMapResolution = 1e-4;                  ///< occupancy-map cell edge [m]
constexpr double kMaxMapResolution = kMaxSize;              ///< occupancy-map cell edge [m]
constexpr int kMaxMapSide = 1 << 15;                        ///< map width or height [cells]
constexpr std::size_t kMaxMapCells = std::size_t{1} << 22;  ///< map width * height [cells]
constexpr double kMaxTrackTime = kMaxDuration;              ///< |track sample time| [s]

// The parser's own bounds (see above).
constexpr std::size_t kMaxSceneFileBytes = std::size_t{4} << 20;  ///< 4 MiB [bytes]
constexpr int kMaxSceneNesting = 64;  ///< flow ([ {) or block (indent, "- ") levels

}  // namespace posh::scene::limits
