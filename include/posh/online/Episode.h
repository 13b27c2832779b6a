#pragma once
/// @file
/// One online episode (docs/design.md §5): a robot executes one control step at a time among moving
/// obstacles under execution and localisation noise, replanning every step with a planner
/// chosen by name.
///  - POSH, GPMP2, GPMPGraph replan by committing the step (prune + warm start) through the OMPL
///    interface: the measured state becomes the ProblemDefinition's new start.
///  - OMPL's sampling planners replan from scratch (clear()) every step under the same time
///    budget, against the obstacle snapshot of that instant, and the robot follows their path at
///    its maximum speed for one step.
/// The executed motion is checked finely in time (samples_per_step per step) against the true
/// moving obstacles and the workspace bounds. All randomness comes from the run's seed.

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "posh/homotopy/HSignature.h"
#include "posh/scene/Scene.h"

namespace posh::online {

struct EpisodeOptions {
  std::string planner = "POSH";                   ///< any name of planners::plannerNames()
  std::map<std::string, std::string> parameters;  ///< planner parameters (key=value)
  /// Monte-Carlo run index: seeds the obstacle motion and the noise. Run r of every planner
  /// sees the same world.
  std::uint64_t run = 0;
  double budget = 0.5;        ///< wall-clock planning budget per step [s]
  int samples_per_step = 10;  ///< collision-check samples of the executed motion per step
  /// Goal tolerance [m]: success needs the final position this close to the goal (0 = the
  /// robot radius).
  double goal_tolerance = 0.0;
  bool record = true;  ///< keep per-step records (plans, graph edges) for drawing
};

/// What happened at one control step (recorded when EpisodeOptions::record).
struct StepRecord {
  double time = 0.0;                                   ///< scene time at the start of the step [s]
  Eigen::Vector3d measured = Eigen::Vector3d::Zero();  ///< position the planner was given
  std::vector<Eigen::Vector3d> plan;                   ///< planned path from the measured state [m]
  bool plan_feasible = false;  ///< the planner reported a collision-free plan
  /// The step rule executed its fallback (brake or evade) instead of the infeasible plan.
  bool fallback = false;
  double compute_ms = 0.0;       ///< wall time of the planner call
  std::string signature;         ///< h-signature of executed prefix + plan (2D; "" in 3D)
  bool homotopy_switch = false;  ///< signature differs from the previous step's
  /// Graph planners in 2D: distinct homotopy classes among the graph's chains this step was
  /// planned over (after the commit and any class keeping, graph::ClassStats); -1 otherwise.
  int classes = -1;
  int classes_available = -1;  ///< what class keeping could reach this step (ClassStats)
  int chains_grown = 0;        ///< chains class keeping grew this step
  /// POSH's search regrowth answered a colliding best path with the search's way this step
  /// (graph::ClassStats::rescued, docs/design.md §4.3).
  bool rescued = false;
  /// Graph planners: the graph's edges as polylines (for pictures); empty otherwise.
  std::vector<std::vector<Eigen::Vector3d>> graph_edges;
};

struct EpisodeMetrics {
  bool success = false;  ///< reached the goal within tolerance at the horizon, never collided
  bool collided = false;
  /// The first collision was with an obstacle that was not there when that step was planned
  /// (steps::SampleCheck::unseen): it appeared on or next to the robot, as people entering a
  /// recording's field of view do. The limit, which knows when they appear, may avoid it.
  bool collided_unseen = false;
  bool reached_goal = false;
  double collision_intensity = 0.0;  ///< % of executed samples in collision
  double distance = 0.0;             ///< path length actually travelled [m]
  int homotopy_switches = 0;
  double time_first_ms = 0.0;        ///< planner call at t = 0 [ms]
  double time_step_median_ms = 0.0;  ///< planner calls at t > 0
  double time_step_p95_ms = 0.0;
  std::vector<double> step_times_ms;  ///< every planner call at t > 0, in step order [ms]
  double time_to_goal = -1.0;         ///< first time within goal tolerance [s]; -1 if never
  double min_clearance = 0.0;  ///< smallest signed distance minus radius over the samples [m]
  int infeasible_steps = 0;    ///< steps whose plan was not collision-free (or missing)
  int fallback_steps = 0;      ///< steps that executed the fallback instead of the plan
  int rescue_steps = 0;        ///< steps whose plan is a search rescue (StepRecord::rescued)
  int steps = 0;
  double final_goal_distance = 0.0;  ///< [m]
};

struct EpisodeResult {
  std::string scene;
  std::string planner;
  std::uint64_t run = 0;
  EpisodeMetrics metrics;
  std::vector<StepRecord> steps;
  /// Executed positions, samples_per_step per step plus the final one, with their times.
  std::vector<Eigen::Vector3d> executed;
  std::vector<double> executed_times;
  std::vector<char> executed_in_collision;
};

/// Runs one episode. @throws std::invalid_argument for an unknown planner or parameter.
EpisodeResult runEpisode(std::shared_ptr<const scene::Scene> scene, const EpisodeOptions& options);

/// Median and 95th percentile (nearest-rank) of a sample; 0 for an empty one.
double percentile(std::vector<double> values, double p);

}  // namespace posh::online
