#pragma once
/// @file
/// A cost-to-go field on the static world (docs/design.md §4.2): the length of the shortest
/// 8-connected (26 in 3D) path of free grid cells to the goal, where a cell is free when no
/// static obstacle is nearer its centre than the robot radius. The receding horizon ties the far
/// end of a window to the goal with it: a window ends where its descent from the robot has
/// covered what the robot can in the window. Made once per goal and static world; queries are
/// table lookups. Knows nothing of OMPL or scenes.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "posh/distance/DistanceSource.h"

namespace posh::graph {

struct CostToGoProblem {
  int dimension = 2;
  Eigen::Vector3d lower = Eigen::Vector3d::Zero();  ///< box [m] (z ignored in 2D)
  Eigen::Vector3d upper = Eigen::Vector3d::Ones();
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();  ///< [m]
  double robot_radius = 0.0;                       ///< [m]
  double time = 0.0;                               ///< when the static obstacles are read [s]
  /// static_obstacles[i] != 0: obstacle i is part of the static world. Empty: every obstacle
  /// the source returns at `time` is (an app's checker, which knows no obstacle kinds).
  std::vector<char> static_obstacles;
  double cell = 0.0;  ///< cell side [m]; 0: half the robot radius, coarser above max_cells
  std::size_t max_cells = std::size_t{1} << 18;
};

class CostToGo {
 public:
  /// Samples the free cells (one distance query each) and runs Dijkstra from the goal's cell.
  /// @throws std::invalid_argument for an empty box or a goal outside it.
  CostToGo(const distance::DistanceSource& source, const CostToGoProblem& problem);

  const Eigen::Vector3d& goal() const { return goal_; }
  double cell() const { return h_; }
  /// Path length to the goal from the free cell nearest p [m]; infinity when none reaches it.
  double cost(const Eigen::Vector3d& p) const;
  /// The point `distance` metres down the field from p (the goal if it is nearer), along cell
  /// centres of ever lower cost.
  Eigen::Vector3d along(const Eigen::Vector3d& p, double distance) const;

 private:
  std::int64_t index(int x, int y, int z) const {
    return (static_cast<std::int64_t>(z) * n_[1] + y) * n_[0] + x;
  }
  void cellOf(const Eigen::Vector3d& p, int c[3]) const;
  Eigen::Vector3d centre(std::int64_t i) const;
  std::int64_t nearestReached(const Eigen::Vector3d& p) const;

  int dim_ = 2;
  int n_[3] = {1, 1, 1};
  double h_ = 1.0;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();  // centre of cell (0, 0, 0)
  Eigen::Vector3d goal_ = Eigen::Vector3d::Zero();
  std::vector<float> cost_;  // per cell [m]; infinity: blocked or unreached
};

}  // namespace posh::graph
