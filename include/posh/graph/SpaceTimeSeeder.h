#pragma once
/// @file
/// The time model of the graph planners (docs/design.md §4.1): before a graph is built, a
/// space-time search (SpaceTimeSearch) against the planner's own, predicted obstacles says
/// whether a collision-free trajectory exists, when it reaches the goal at the earliest, and
/// gives one trajectory per chain, each kept near the chain's half-ellipse. The graph then ends
/// at slack times that arrival instead of at the scene's horizon, and its chains start from
/// trajectories that are collision-free under the prediction instead of from ellipses that may
/// cut through an obstacle. Knows nothing of OMPL or scenes.

#include <Eigen/Core>
#include <vector>

#include "posh/distance/DistanceSource.h"
#include "posh/graph/SpaceTimeSearch.h"
#include "posh/graph/TrajectoryGraph.h"

namespace posh::graph {

/// Fewest layers of a graph sized by the earliest arrival: a robot at its goal still holds a
/// graph of this many steps, which the optimisation can bend away from an obstacle that is
/// predicted to cross the goal.
inline constexpr int kMinArrivalLayers = 4;
/// Fewest layers of a graph cut short by its world's deadline (a scene's horizon): in the last
/// kMinArrivalLayers steps the graph ends at the deadline, not after it, so that what the
/// prediction says of the time after the episode cannot push the robot off the goal it must be
/// at then (2 of the 174 tuning windows ended off the goal so). Two: the search's fewest.
inline constexpr int kMinDeadlineLayers = 2;

struct SeedRequest {
  Eigen::VectorXd start;  ///< position now (D entries) [m]
  Eigen::VectorXd goal;   ///< [m]
  double time = 0.0;      ///< now, the source's clock [s]
  int max_layers = 2;     ///< layers of dt the graph may take at most (the time left)
  /// 0: the arrival is fixed at max_layers (seeds only); else the graph ends at
  /// max(kMinArrivalLayers, ceil(slack * earliest arrival layer)), at most max_layers.
  double slack = 0.0;
  bool seeds = true;    ///< extract one seed per chain
  bool frozen = false;  ///< the source is read at `time` only (prediction none, no clock)
  /// Search only this box's part of the world's (a receding horizon's window), so the search's
  /// cost follows the window, not the route. [m]
  bool clip_box = false;
  /// Radius of the goal ball [m]; 0: one cell. A window end is a point on the static world's
  /// shortest path that a moving obstacle may cover: the search ends anywhere near it.
  double goal_tolerance = 0.0;
  Eigen::Vector3d lower = Eigen::Vector3d::Zero(), upper = Eigen::Vector3d::Zero();
  /// Given (each max_layers + 1 positions, slack 0): one seed per guide, the trajectory of the
  /// search nearest it layer by layer, instead of one per chain. A graph's path that the
  /// prediction says collides is replaced by the nearest one that does not
  /// (ClassKeeper::rescue), and class keeping's candidates by the ways nearest them.
  const std::vector<std::vector<Eigen::VectorXd>>* guides = nullptr;
  /// Only ways clear of the obstacles by the robot radius plus the safety distance (otherwise,
  /// failing those, ways at the radius alone). Ways executed as found, before the optimisation
  /// smooths them, need the margin: on the narrow passage (runs 100-119) rescues at the radius
  /// alone collided in 3 of 20 episodes, with the margin in 1.
  bool margin_only = false;
};

struct SeedPlan {
  bool feasible = false;          ///< the search found a trajectory under the prediction
  int layers = 0;                 ///< the graph's layers N (max_layers when the arrival is fixed)
  double earliest_arrival = 0.0;  ///< after `time` [s]; NaN when infeasible
  /// One position per layer (N + 1) for each chain seeded from the search; an empty entry keeps
  /// the chain's half-ellipse (its seed would repeat an earlier chain's homotopy class).
  std::vector<std::vector<Eigen::VectorXd>> seeds;
  double search_ms = 0.0;  ///< wall time of the search and the seeds [ms]
  /// Feasible: where the search's trajectory nearest the goal ends (in the goal ball); every
  /// seed ends there, the graph's goal node should too.
  Eigen::VectorXd end;
};

class SpaceTimeSeeder {
 public:
  /// `source` and `world` outlive the seeder. `world` holds what does not change between builds:
  /// the box, robot radius, speed limit, static obstacles, obstacle speed bound, appearances
  /// (start, goal, times and tolerance are set per request).
  SpaceTimeSeeder(const distance::DistanceSource& source, const SpaceTimeProblem& world);

  /// `settings` are the graph's resolved settings (dt, chains, ellipse_ratio). Never throws for
  /// a problem the search refuses (too large a box, ...): the plan is then infeasible.
  SeedPlan plan(const TrajectoryGraphSettings& settings, const SeedRequest& request);

 private:
  const distance::DistanceSource& source_;
  SpaceTimeProblem problem_;
  std::vector<distance::ObstacleDisc> discs_;  // scratch
};

}  // namespace posh::graph
