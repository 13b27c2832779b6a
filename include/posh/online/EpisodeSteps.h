#pragma once
/// @file
/// The parts of one online episode step (runEpisode in Episode.h is their loop), each testable
/// alone: the planner call, the motion it commands, the executed samples of that motion, their
/// check against the true scene, and the episode's metrics.

#include <Eigen/Core>
#include <limits>
#include <memory>
#include <vector>

#include <ompl/base/Planner.h>
#include <ompl/base/ProblemDefinition.h>

#include "posh/online/Episode.h"
#include "posh/scene/Scene.h"
#include "posh/scene/SceneDistance.h"

namespace posh::planners {
class GraphPlanner;
}

namespace posh::online::steps {

/// One planner call from `measured` (a full replan for sampling planners, which are cleared
/// first and their path then shortcut with what is left of the budget; a committed step for
/// the graph planners; ORCA's next velocity, from the one it chose at the last step).
struct PlanOutcome {
  ompl::base::PlannerStatus status;
  double compute_ms = 0.0;  ///< wall time of the call, shortcutting included
  /// The plan the robot follows is feasible. A sampling planner's when it is an exact solution;
  /// a graph planner's by its own check of the whole plan (obstacles at each state's planned
  /// time as `prediction` sees them, bounds, max_speed): its OMPL status judges the path
  /// against the obstacles frozen now, which a plan against predicted motion crosses on purpose.
  /// ORCA's when its velocity satisfied every neighbour's half-plane (its one-step path is
  /// approximate by OMPL's measure until the goal is one step away).
  bool feasible = false;
};
PlanOutcome planStep(ompl::base::Planner& planner, ompl::base::ProblemDefinition& pdef,
                     const Eigen::Vector3d& measured, int dimension, double budget_s,
                     bool graph_planner);

/// The motion commanded over one step of dt seconds.
struct Motion {
  enum class Kind {
    /// Graph planners: a cubic Hermite from the true state to the planned state at dt, pulled
    /// in to what the robot's max_speed reaches in dt.
    Hermite,
    /// Sampling planners: along the planned polyline at maximum speed, from where the robot
    /// really is (the plan starts at the measured position).
    Polyline,
  };
  Kind kind = Kind::Hermite;
  Eigen::Vector3d target = Eigen::Vector3d::Zero();           ///< planned end of the step
  Eigen::Vector3d target_velocity = Eigen::Vector3d::Zero();  ///< [m/s]
  std::vector<Eigen::Vector3d> plan;  ///< the whole planned path (for records and homotopy)
};

/// A graph planner's motion: to its plannedStateAt(dt) (stay at `position` without a plan),
/// the target no farther than max_speed * dt from `position` and the target velocity no faster
/// than max_speed [m/s]: the robot cannot execute a faster plan (a cross edge between chains
/// metres apart) any more than a sampling planner's robot can.
Motion graphMotion(const planners::GraphPlanner& planner, int dimension, double dt,
                   const Eigen::Vector3d& position, double max_speed);
/// A sampling planner's motion along `plan` (empty: stay at `position`).
Motion polylineMotion(std::vector<Eigen::Vector3d> plan, const Eigen::Vector3d& position,
                      const Eigen::Vector3d& measured, double max_speed, double dt);

/// What the step rule does with an infeasible plan (planner parameter `fallback`): follow it
/// (None), brake and hold, or evade along the predicted clearance gradient. Either fallback is
/// executed only when the plan's step is predicted to collide and the fallback keeps more
/// predicted clearance (fallbackWins()).
enum class Fallback { None, Brake, Evade, Orca };
/// The planner's `fallback` parameter; None for planners that do not declare it.
Fallback plannerFallback(const ompl::base::Planner& planner);
/// The planner's `prediction_window` parameter [s]; 0 for planners that do not declare it.
double plannerPredictionWindow(const ompl::base::Planner& planner);
/// The planner's numeric parameter `name` (`fallback_margin`, `evade_directions`, ...); 0 for
/// planners that do not declare it.
double plannerNumber(const ompl::base::Planner& planner, const std::string& name);

/// Brake and hold: a Hermite from the true state to `position` at rest (it overshoots by at
/// most 4/27 of velocity * dt, then stops).
Motion brakeMotion(const Eigen::Vector3d& position);
/// Evade: gradient ascent on the clearance to the predicted obstacles at `time` + dt from the
/// measured position, in sub-steps that together move max_speed * dt, the robot kept inside the
/// workspace by its radius; the target is that point relative to the true `position`, at rest.
Motion evadeMotion(const scene::SceneDistance& predicted, const scene::Scene& scene,
                   const Eigen::Vector3d& position, const Eigen::Vector3d& measured, double time,
                   double dt, double max_speed);
/// Evade among candidates (planner parameter `evade_directions` = `directions` > 0): the
/// gradient ascent of evadeMotion(), staying, and stopping points `directions` evenly spread
/// directions away at half and at full max_speed * dt (inside the workspace by the robot
/// radius), the one of most predictedClearance() taken (the ascent on ties). The ascent follows
/// the nearest obstacle only, and in a crowd it climbed into the next one.
Motion evadeAmong(const scene::SceneDistance& predicted, const scene::Scene& scene,
                  const Eigen::Vector3d& position, const Eigen::Vector3d& measured,
                  const Eigen::Vector3d& velocity, double time, double dt, double max_speed,
                  int samples, int directions);
/// Smallest clearance (signed distance minus the robot radius) [m] to the predicted obstacles
/// of `motion` executed from the measured state over [time, time + dt] (`samples` samples,
/// noise-free), and of where it leads at time + 2 dt: held at the target when it ends at rest,
/// else moving on at the target velocity.
double predictedClearance(const Motion& motion, const scene::SceneDistance& predicted,
                          const scene::Scene& scene, const Eigen::Vector3d& measured,
                          const Eigen::Vector3d& velocity, double time, double dt, double max_speed,
                          int samples);
/// Whether the fallback replaces the plan's step: the plan is infeasible, its step's predicted
/// clearance (predictedClearance()) is below `margin` [m] (planner parameter
/// `fallback_margin`; 0: predicted to collide) and the fallback keeps strictly more predicted
/// clearance. A plan that is infeasible only further ahead is followed: braking whenever some
/// later part of the plan was infeasible kept robots from their goals (docs/benchmarks.md).
bool fallbackWins(bool plan_feasible, double plan_clearance, double fallback_clearance,
                  double margin = 0.0);

/// The executed position at fraction s in [0, 1] of the step: the commanded motion from the
/// true state (position, velocity) ending at `executed_end` (the target plus execution noise).
Eigen::Vector3d motionSample(const Motion& motion, const Eigen::Vector3d& position,
                             const Eigen::Vector3d& velocity, const Eigen::Vector3d& measured,
                             const Eigen::Vector3d& executed_end, double s, double dt,
                             double max_speed);

/// One executed sample against the true scene: clearance = signed distance to the nearest
/// obstacle at `time` minus the robot radius [m], and -1 outside the workspace (leaving the
/// workspace counts as a collision, as deep as the metric needs to show it).
struct SampleCheck {
  double clearance = 0.0;
  bool hit = false;  ///< clearance < 0 or outside the workspace
  /// A hit by an obstacle that was not there at `observed` (the time the step was planned): it
  /// appeared during the step (a person entering a recording's field of view), so no planner
  /// that knows the present only could have seen it.
  bool unseen = false;
};
/// The sample at `p`, `time` against the true world; `observed` is when the step was planned.
SampleCheck checkSample(const scene::SceneDistance& truth, const scene::Scene& scene,
                        const Eigen::Vector3d& p, double time, double observed);

/// The sample-based metrics of an episode, accumulated as the robot moves.
class SampleTally {
 public:
  /// Records one executed sample (and its distance from the previous one) in `result`.
  void add(const Eigen::Vector3d& p, double time, const SampleCheck& check, EpisodeResult& result);
  /// Writes collided, collided_unseen, collision_intensity, min_clearance and distance into `m`.
  void finish(EpisodeMetrics& m) const;
  int samples() const { return total_; }

 private:
  int collided_ = 0;
  bool first_hit_unseen_ = false;
  int total_ = 0;
  double distance_ = 0.0;
  double min_clearance_ = std::numeric_limits<double>::infinity();
};

/// The end-of-episode metrics from the final position and the planner call times.
void finishMetrics(EpisodeMetrics& m, const Eigen::Vector3d& final_position,
                   const Eigen::Vector3d& goal, double tolerance, std::vector<double> step_ms);

}  // namespace posh::online::steps
