#pragma once
/// @file
/// The Monte-Carlo benchmark harness (docs/design.md §9): every (scene, planner, run r) online
/// episode (posh::online::runEpisode with run index r, so run r of every planner sees the same
/// world), spread over threads with a work queue, and the paper's aggregate metrics.
/// Episodes are stored by (scene, planner, run) index, so results do not depend on the thread
/// count (graph planners are deterministic given the seed as long as their optimisation
/// finishes within the per-step budget; OMPL's sampling planners are randomised by OMPL).

#include <cstdint>
#include <iosfwd>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "posh/bench/BenchConfig.h"
#include "posh/bench/Limit.h"
#include "posh/online/Episode.h"
#include "posh/scene/Scene.h"

namespace posh::bench {

struct BenchOptions {
  std::vector<std::shared_ptr<const scene::Scene>> scenes;  ///< names must be distinct
  /// Registered planner names (planners::plannerNames()) or variants of the config.
  std::vector<std::string> planners = {"POSH", "GPMP2", "GPMPGraph"};
  int runs = 10;  ///< Monte-Carlo runs per (scene, planner): run indices first_run .. + runs - 1
  /// First run index (seed of the obstacle motion and the noise). Another range of runs gives
  /// other worlds: tune on one range, report on another.
  std::uint64_t first_run = 0;
  unsigned threads = 0;       ///< worker threads; 0 = std::thread::hardware_concurrency()
  double budget = 0.5;        ///< planning budget per step [s]
  int samples_per_step = 10;  ///< collision-check samples of the executed motion per step
  /// Command-line parameters, applied last. "key=value" goes to every selected planner that
  /// declares `key` (an error if none does); "PLANNER.key=value" to that planner only.
  std::vector<std::pair<std::string, std::string>> parameters;
  BenchConfig config;  ///< per-planner settings (config/bench.yaml)
  /// Compute the limit (bench/Limit.h) once per (scene, run).
  bool limit = true;
  /// A scene whose start is in collision at t = 0 (in any of the runs' worlds) aborts the
  /// benchmark with BenchError; otherwise it is skipped and listed in BenchResult::skipped.
  bool strict = false;
  std::ostream* progress = nullptr;  ///< one line per finished episode, if set
  /// Shard shard_index of shard_count (posh bench --shard K/N, posh/bench/Shards.h): only the
  /// episodes whose index (BenchResult::at's order) is shard_index modulo shard_count run.
  std::size_t shard_index = 0;
  std::size_t shard_count = 1;
};

/// A planner column of the benchmark with its final parameters.
struct PlannerSpec {
  std::string label;           ///< name in the outputs (the planner's name or the variant's)
  std::string planner;         ///< registered planner
  bool graph_planner = false;  ///< POSH, GPMP2, GPMPGraph
  std::map<std::string, std::string> parameters;  ///< what is applied (config + command line)
  std::map<std::string, std::string> settings;    ///< every declared parameter after applying
};

/// Checks the planner names and every parameter (config and command line) against the
/// planners, and returns the columns in the order of options.planners.
/// @throws BenchError listing the valid planners or the planner's parameters; errors from the
/// config file name its file:line.
std::vector<PlannerSpec> resolvePlanners(const BenchOptions& options);

struct EpisodeOutcome {
  std::string scene;
  std::string planner;  ///< label
  std::uint64_t run = 0;
  online::EpisodeMetrics metrics;
  double wall_seconds = 0.0;  ///< wall time of the whole episode
};

/// A scene left out because its start is in collision at t = 0.
struct SkippedScene {
  std::string scene;
  std::string reason;
};

struct BenchResult {
  int runs = 0;
  std::uint64_t first_run = 0;      ///< run index of the first run (BenchOptions::first_run)
  std::vector<std::string> scenes;  ///< scene names, in input order
  /// The scenes themselves (shared with BenchOptions::scenes, so a result outlives its options;
  /// null entries are allowed for results built in code).
  std::vector<std::shared_ptr<const scene::Scene>> scene_data;
  std::vector<PlannerSpec> planners;
  /// Index (scene * planners + planner) * runs + run.
  std::vector<EpisodeOutcome> episodes;
  /// The limit per (scene, run), index scene * runs + run; empty when not computed.
  std::vector<LimitOutcome> limits;
  /// Scenes not run (start in collision at t = 0), in input order; not in `scenes`.
  std::vector<SkippedScene> skipped;
  unsigned threads = 1;
  double budget = 0.0;
  double wall_seconds = 0.0;
  std::string started;  ///< local date and time the benchmark started
  /// BenchOptions::shard_index / shard_count; episodes outside the shard are left default
  /// (empty scene name) and must not be aggregated (posh/bench/Shards.h merges shards).
  std::size_t shard_index = 0;
  std::size_t shard_count = 1;

  /// `run` counts from 0 (the episode's run index is first_run + run).
  const EpisodeOutcome& at(std::size_t scene, std::size_t planner, std::size_t run) const {
    return episodes[(scene * planners.size() + planner) * static_cast<std::size_t>(runs) + run];
  }
  /// The limit of (scene, run); null when limits were not computed.
  const LimitOutcome* limitAt(std::size_t scene, std::size_t run) const {
    const std::size_t i = scene * static_cast<std::size_t>(runs) + run;
    return i < limits.size() ? &limits[i] : nullptr;
  }
};

/// Runs every episode, and the limit of every (scene, run) first. Scenes whose start is in
/// collision at t = 0 are skipped (BenchResult::skipped) unless options.strict.
/// @throws BenchError for invalid input (before any episode runs; every scene skipped; with
/// strict, a start in collision), and rethrows the first exception an episode raised (the other
/// workers stop early).
BenchResult runBenchmark(const BenchOptions& options);

/// The paper's metrics over a group of episodes of one planner.
struct Aggregate {
  std::string planner;  ///< label
  std::string scene;    ///< scene name, scene-set name, or "all"
  int runs = 0;
  double success_rate = 0.0;  ///< 0 .. 1
  /// Mean collision intensity [%] over the runs that collided (the paper's use), 0 if none.
  double collision_intensity = 0.0;
  double distance = 0.0;           ///< mean [m]
  double homotopy_switches = 0.0;  ///< mean
  double time_first_ms = 0.0;      ///< mean of the t = 0 planner calls
  double time_step_ms = 0.0;       ///< median of all planner calls at t > 0 of the group
  double time_step_p95_ms = 0.0;   ///< their 95th percentile (nearest rank)
  // ---- beyond the paper ----
  int successes = 0;
  int collided_runs = 0;
  /// Runs whose first collision was with an obstacle not there when the step was planned
  /// (online::EpisodeMetrics::collided_unseen).
  int collided_unseen_runs = 0;
  double collision_intensity_all = 0.0;  ///< mean over all runs [%]
  double time_to_goal = 0.0;             ///< mean over the successes [s]; NaN if none
  double min_clearance = 0.0;            ///< mean [m]
  double infeasible_steps = 0.0;         ///< mean
  double fallback_steps = 0.0;           ///< mean steps the step rule's fallback executed
  double rescue_steps = 0.0;             ///< mean steps planned along a search rescue
  double steps = 0.0;                    ///< mean
  // ---- the limit (NaN / 0 when it was not computed) ----
  int feasible_runs = 0;       ///< episodes the limit found feasible
  double feasible_rate = 0.0;  ///< feasible_runs / runs
  /// Runs neither found feasible nor proven infeasible / runs (LimitOutcome::proven_infeasible).
  double limit_undecided_rate = 0.0;
  double limit_time_to_goal = 0.0;      ///< mean earliest arrival over the feasible [s]
  double success_among_feasible = 0.0;  ///< successes on feasible episodes / feasible_runs
  /// Mean over the successes on feasible episodes of time to goal / earliest arrival.
  double time_to_goal_ratio = 0.0;
  double limit_ms = 0.0;    ///< mean cost of the limit per episode [ms]
  double episode_ms = 0.0;  ///< mean wall time of this planner's episodes [ms]
};

/// Aggregates the episodes of planner `planner` over the scenes `scenes` (indices).
Aggregate aggregate(const BenchResult& result, std::size_t planner,
                    const std::vector<std::size_t>& scenes, const std::string& scene_label);

/// Per (scene, planner), scene-major in input order.
std::vector<Aggregate> perScene(const BenchResult& result);
/// Per planner over all scenes (scene "all").
std::vector<Aggregate> totals(const BenchResult& result);

/// The set a scene belongs to in the tables: its family for forest_*, passage_* and crossing_*
/// (the generated families), the recording for its time windows (<recording>_wK), otherwise
/// its own name.
std::string sceneSet(const std::string& scene_name);

}  // namespace posh::bench
