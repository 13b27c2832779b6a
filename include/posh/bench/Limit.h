#pragma once
/// @file
/// The benchmark's limit row (docs/design.md §9.1): for one (scene, run), whether a collision-free
/// trajectory to the goal exists at all and its earliest arrival, by a space-time search
/// (graph::SpaceTimeSearch) with full knowledge of the true obstacle motion of that run's world,
/// at the episode's own collision-check times, speed limit and goal tolerance, execution noise
/// off.

#include <cstdint>
#include <memory>
#include <vector>

#include "posh/graph/SpaceTimeSearch.h"
#include "posh/scene/Scene.h"

namespace posh::bench {

struct LimitOutcome {
  bool computed = false;  ///< false: not asked for (BenchOptions::limit off)
  bool feasible = false;  ///< a collision-free trajectory found (conservative: proven)
  /// Not feasible, and the optimistic bound proves that no trajectory exists (otherwise the
  /// verdict is undecided: the conservative grid may have missed one).
  bool proven_infeasible = false;
  int searches = 0;  ///< SpaceTimeSearch::solve() calls it took
  /// Earliest arrival within the goal tolerance at a control-step boundary [s]; NaN if
  /// infeasible. Comparable to online::EpisodeMetrics::time_to_goal.
  double time_to_goal = 0.0;
  double wall_ms = 0.0;  ///< cost of the search
  double resolution = 0.0;
  int layer_stride = 1;
  std::int64_t distance_queries = 0;
};

/// The times at which online::runEpisode checks the executed motion for collisions:
/// samples_per_step per control step, then the horizon, computed as the episode computes them.
std::vector<double> episodeCheckTimes(const scene::Scene& scene, int samples_per_step);

/// The limit of run `run` of `scene` (goal tolerance 0 = the robot radius, as in the episode).
/// With automatic layers and cells (options.layer_stride and resolution 0) a search that finds
/// nothing is repeated without inflation between checks (one check per layer, a reach of one
/// cell), and if that finds nothing either, the optimistic bound decides whether infeasibility
/// is proven. With them given, one conservative search answers.
/// @throws std::invalid_argument for a scene the search cannot take (see SpaceTimeSearch).
LimitOutcome computeLimit(const std::shared_ptr<const scene::Scene>& scene, std::uint64_t run,
                          int samples_per_step, double goal_tolerance = 0.0,
                          const graph::SpaceTimeOptions& options = {});

}  // namespace posh::bench
