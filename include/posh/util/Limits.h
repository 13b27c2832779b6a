#pragma once
// Limits shared by layers that cannot see each other: the scene loader checks a scene against
// them when it loads, the trajectory graph and the planners when they are configured, so a scene
// that loads is a scene every planner can be built for.

#include <cstddef>

namespace posh::util {

/// Most support states N (time steps from start to goal) of a trajectory graph, and therefore
/// the most horizon layers (duration / dt) a scene may have. The graph's memory and the sparse
/// factorisation grow linearly in N per chain; 10000 keeps one plan well below a second per LM
/// iteration on the committed scenes' obstacle counts.
constexpr int kMaxSupportStates = 10000;

/// Largest speed [m/s] a scene may give a robot or an obstacle, and the largest robot speed a
/// planner may be configured with: speeds times the longest horizon stay far below the
/// coordinate range's squared-distance bound.
constexpr double kMaxSpeed = 1e4;

/// Smallest robot max_speed [m/s]: the lower end of the graph planners' max_speed parameter,
/// and the scene loader holds a scene's robot to it, so a scene that loads is one every planner
/// can be configured for (a slower robot used to load and then fail every plan).
constexpr double kMinRobotSpeed = 1e-3;

/// Goal threshold [m] of the OMPL problems POSH's tools pose (posh plan, posh run, posh bench,
/// the demos and perf programs): a path is EXACT when it ends this close to the goal state.
constexpr double kGoalThreshold = 0.05;

/// Most cells of the signed distance field a graph planner samples from an isValid-only validity
/// checker (parameter sdf_resolution, checked in setup() against the state-space bounds). Every
/// cell costs one isValid call and about 17 bytes (validity, distance, transform scratch), so
/// 2^20 cells (1024 x 1024 in 2D, 101^3 in 3D) keep setup() near a second and below 20 MB.
constexpr std::size_t kMaxDistanceFieldCells = std::size_t{1} << 20;

}  // namespace posh::util
