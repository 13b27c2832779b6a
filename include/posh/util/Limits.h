#pragma once
// Limits shared by layers that cannot see each other: the scene loader checks a scene against
// them when it loads, the trajectory graph and the planners when they are configured, so a scene
// that loads is a scene every planner can be built for.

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

}  // namespace posh::util
