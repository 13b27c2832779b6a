#pragma once
/// @file
/// ORCA (optimal reciprocal collision avoidance, van den Berg et al. 2011) as an OMPL planner:
/// the classic reactive baseline of crowd navigation (docs/design.md §15). Each solve() picks
/// one velocity, the one nearest the goal-directed preferred velocity that every neighbour's
/// ORCA half-plane admits (solver::nearestVelocity), and answers a one-step path along it: an
/// approximate solution unless that step reaches the goal. It knows the obstacles' poses and
/// velocities now, nothing of their future, and looks at no map beyond the nearest point of
/// each obstacle. Plans only on a POSH scene (ompl_bridge::SceneValidityChecker) in 2D.
///
/// Neighbours: every obstacle whose surface is within `neighbor_distance` of the robot, as the
/// disc of its bounding radius that touches its nearest surface point (a disc obstacle is that
/// disc itself; a wall becomes a large disc tangent to it), moving at its observed velocity.
/// Static obstacles (and the map) give hard half-planes over `static_time_horizon`, moving ones
/// soft half-planes over `time_horizon`, all with the robot radius plus `safety_distance`.
/// Successive solves on one problem remember the velocity chosen last as ORCA's optimisation
/// velocity; clear() forgets it.

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include <ompl/base/Planner.h>

#include "posh/distance/DistanceSource.h"
#include "posh/planners/ExplainedPlanner.h"
#include "posh/solver/VelocityProgram.h"

namespace posh::scene {
class DynamicScene;
class SceneDistance;
}  // namespace posh::scene

namespace posh::planners {

/// ORCA's settings (the planner's parameters of the same names).
struct OrcaSettings {
  double safety_distance = 0.5;      ///< [m] beyond the robot radius
  double time_horizon = 2.0;         ///< [s] moving obstacles
  double static_time_horizon = 1.0;  ///< [s] static obstacles, the map, the workspace bounds
  double neighbor_distance = 10.0;   ///< [m] obstacle surfaces nearer than this are neighbours
  double responsibility = 1.0;       ///< share of the avoidance (1: obstacles that do not react)
};

/// One ORCA velocity choice on a POSH scene at its current time: the neighbours as the
/// planner's header says, their half-planes, and the velocity program. Shared by the ORCA
/// planner and the online step rule's `fallback = orca`. 2D.
class OrcaStep {
 public:
  /// `scene` outlives this object; `lower`/`upper` the workspace box the robot's centre keeps
  /// within (minus its radius) [m].
  OrcaStep(const scene::DynamicScene& scene, const Eigen::Vector2d& lower,
           const Eigen::Vector2d& upper);
  ~OrcaStep();
  /// The velocity for a robot at `position` moving at `own` that prefers `preferred`, for a
  /// step of the scene's dt, with the scene's robot radius and max_speed.
  solver::VelocityChoice choose(const Eigen::Vector2d& position, const Eigen::Vector2d& own,
                                const Eigen::Vector2d& preferred, const OrcaSettings& settings);
  /// Whether a static obstacle (or the map) covers a robot centred at p.
  bool staticObstacleCovers(const Eigen::Vector2d& p);

 private:
  const scene::DynamicScene& scene_;
  std::unique_ptr<scene::SceneDistance> distance_;  // true poses, read at the scene's time only
  std::vector<char> static_obstacles_;              // per obstacle; the map (last) is static
  Eigen::Vector2d lower_, upper_;
  std::vector<distance::ObstacleDistance> near_;  // scratch
  std::vector<solver::HalfPlane> hard_, soft_;    // scratch
};

class ORCA final : public ompl::base::Planner, public ExplainedPlanner {
 public:
  explicit ORCA(const ompl::base::SpaceInformationPtr& si);
  ~ORCA() override;

  using ompl::base::Planner::solve;
  ompl::base::PlannerStatus solve(const ompl::base::PlannerTerminationCondition& ptc) override;
  void setup() override;
  void clear() override;
  void getPlannerData(ompl::base::PlannerData& data) const override;

  /// Whether the last solve's velocity satisfied every half-plane (no neighbour is predicted,
  /// at constant velocities, to come within the safety distance in its horizon).
  bool lastStepFeasible() const { return last_feasible_; }
  /// Why setup() failed ("" when it did not).
  const std::string& setupError() const override { return setup_error_; }
  /// The last solve's velocity [m/s] (2 entries).
  const Eigen::Vector2d& lastVelocity() const { return velocity_; }

  /// The parameters, set through OMPL's params() (safety_distance, time_horizon,
  /// static_time_horizon, neighbor_distance, responsibility; a value outside its range is
  /// rejected, the range in the message and in the parameter's range suggestion).
  const OrcaSettings& settings() const { return settings_; }
  /// Sets one parameter from text; "" on success, else why not (unknown name, not a finite
  /// number, outside the range), without changing it. OMPL's params().setParam says only false.
  std::string setParameter(const std::string& name, const std::string& value) override;

 private:
  struct World;  // the scene, its distances and the obstacles' kinds, made in setup()
  std::string makeWorld();

  OrcaSettings settings_;

  std::unique_ptr<World> world_;
  std::string setup_error_;
  Eigen::Vector2d velocity_ = Eigen::Vector2d::Zero();  // chosen at the last solve [m/s]
  double velocity_time_ = -1.0;  // the scene time it was chosen at [s]; < 0: none yet
  bool last_feasible_ = false;
};

}  // namespace posh::planners
