#include "posh/bench/Limit.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "posh/scene/DynamicScene.h"
#include "posh/scene/SceneDistance.h"
#include "posh/scene/SpaceTimeHints.h"

namespace posh::bench {

std::vector<double> episodeCheckTimes(const scene::Scene& sc, int samples_per_step) {
  if (samples_per_step < 1) throw std::invalid_argument("samples_per_step must be >= 1");
  const double dt = sc.horizon.dt;
  const int steps = sc.horizon.layers();
  std::vector<double> times;
  times.reserve(static_cast<std::size_t>(steps) * samples_per_step + 1);
  // As runEpisode: the scene time advances by dt per step (DynamicScene::advance adds it), the
  // samples sit at t + (i / samples_per_step) dt, and the final position is checked at the end.
  double t = 0.0;
  for (int step = 0; step < steps; ++step) {
    for (int i = 0; i < samples_per_step; ++i) {
      const double s = static_cast<double>(i) / samples_per_step;
      times.push_back(t + s * dt);
    }
    t += dt;
  }
  times.push_back(t);
  return times;
}

LimitOutcome computeLimit(const std::shared_ptr<const scene::Scene>& sc, std::uint64_t run,
                          int samples_per_step, double goal_tolerance,
                          const graph::SpaceTimeOptions& options) {
  if (!sc) throw std::invalid_argument("computeLimit: no scene");
  const auto t0 = std::chrono::steady_clock::now();
  const scene::DynamicScene world(sc, run);
  const scene::SceneDistance truth(world);  // true poses at any time, as the episode checks
  graph::SpaceTimeProblem problem;
  problem.dimension = sc->dimension();
  problem.lower = sc->workspace.lower;
  problem.upper = sc->workspace.upper;
  problem.start = sc->start;
  problem.goal = sc->goal;
  problem.goal_tolerance = goal_tolerance > 0 ? goal_tolerance : sc->robot.radius;
  problem.robot_radius = sc->robot.radius;
  problem.max_speed = sc->robot.max_speed;
  problem.times = episodeCheckTimes(*sc, samples_per_step);
  problem.arrival_stride = samples_per_step;
  {
    scene::MotionHints hints = scene::motionHints(*sc);
    problem.static_obstacles = std::move(hints.static_obstacles);
    problem.max_obstacle_speed = hints.max_obstacle_speed;
    problem.appear_times = std::move(hints.appear_times);
    problem.vanish_times = std::move(hints.vanish_times);
  }
  graph::SpaceTimeSearch search(truth, options);
  graph::SpaceTimeResult r = search.solve(problem);
  LimitOutcome out;
  out.computed = true;
  out.searches = 1;
  const bool automatic = options.layer_stride == 0 && !(options.resolution > 0) &&
                         options.bound == graph::SpaceTimeOptions::Bound::Conservative;
  if (!r.feasible && automatic) {
    // Inflation between checks is what misses tight passes most (measured on forest seeds 6
    // and 9 of `posh bench --family forest`): again with a check per layer.
    graph::SpaceTimeOptions exact = options;
    exact.max_inflation_per_radius = 0.0;
    exact.reach_cells = 1.0;
    graph::SpaceTimeSearch retry(truth, exact);
    const graph::SpaceTimeResult again = retry.solve(problem);
    ++out.searches;
    if (again.feasible) {
      r = again;
    } else {
      graph::SpaceTimeOptions optimistic = options;
      optimistic.bound = graph::SpaceTimeOptions::Bound::Optimistic;
      optimistic.layer_stride = samples_per_step;
      graph::SpaceTimeSearch bound(truth, optimistic);
      out.proven_infeasible = !bound.solve(problem).feasible;
      ++out.searches;
    }
  }
  out.feasible = r.feasible;
  out.time_to_goal = r.feasible ? r.arrival_time : std::numeric_limits<double>::quiet_NaN();
  out.resolution = r.resolution;
  out.layer_stride = r.layer_stride;
  out.distance_queries = r.distance_queries;
  out.wall_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace posh::bench
