#pragma once
/// @file
/// A cost-to-go field on the static world (docs/design.md §4.2): the length of the shortest
/// 8-connected (26 in 3D) path of free grid cells to the goal, where a cell is free when no
/// static obstacle is nearer its centre than the robot radius. The receding horizon ties the far
/// end of a window to the goal with it: a window ends where its descent from the robot has
/// covered what the robot can in the window. Made once per goal and static world; queries are
/// table lookups. Knows nothing of OMPL or scenes.

#include <Eigen/Core>
#include <cmath>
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

/// No static obstacle (static_obstacles as in CostToGoProblem; empty: every obstacle) within
/// `radius` of p at time t [s]: the disc of a robot of that radius fits there in the static
/// world. `scratch` holds the query's obstacles (kept to avoid an allocation per call).
bool clearOfStaticObstacles(const distance::DistanceSource& source, const Eigen::Vector3d& p,
                            double radius, double t, const std::vector<char>& static_obstacles,
                            std::vector<distance::ObstacleDistance>& scratch);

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
  void coords(std::int64_t i, int c[3]) const;  // cell index -> x, y, z
  /// f(j, length [m]) for the 8 (2D) or 26 (3D) neighbours j of cell i inside the grid.
  template <class F>
  void forNeighbours(std::int64_t i, F&& f) const {
    int c[3];
    coords(i, c);
    const int zr = dim_ == 3 ? 1 : 0;
    for (int dz = -zr; dz <= zr; ++dz) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          if (dx == 0 && dy == 0 && dz == 0) continue;
          const int x = c[0] + dx, y = c[1] + dy, z = c[2] + dz;
          if (x < 0 || y < 0 || z < 0 || x >= n_[0] || y >= n_[1] || z >= n_[2]) continue;
          f(index(x, y, z), h_ * std::sqrt(static_cast<double>(dx * dx + dy * dy + dz * dz)));
        }
      }
    }
  }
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
