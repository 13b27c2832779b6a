#pragma once
// The graph of the speed-limit and static-clearance tests: two chains on wide half-ellipses
// either side of the straight line from kStart to kGoal (5 m from it at mid-way), cross edges at
// every layer (R_I = 1) with a weak prior (Q_I = 1e6), so a cross edge spans metres in one dt.
// 10 s from start to goal, 10 m apart: 1 m/s in a straight line.
#include <Eigen/Core>

#include "posh/graph/TrajectoryGraph.h"

namespace posh::testing {

inline posh::graph::TrajectoryGraphSettings wideGraph(double max_speed) {
  posh::graph::TrajectoryGraphSettings s;
  s.chains = 2;
  s.interconnect_ratio = 1.0;
  s.interconnect_noise = 1e6;
  s.ellipse_ratio = 1.0;
  s.support_states = 20;
  s.dt = 0.5;
  s.max_speed = max_speed;
  return s;
}

inline const Eigen::Vector4d kWideStart(-5, 0, 0, 0);
inline const Eigen::Vector2d kWideGoal(5, 0);

}  // namespace posh::testing
