#include "posh/online/Episode.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>

#include "posh/ompl_bridge/OmplScene.h"
#include "posh/planners/GraphPlanner.h"
#include "posh/planners/PlannerRegistry.h"
#include "posh/util/Random.h"

namespace posh::online {

namespace ob = ompl::base;
namespace og = ompl::geometric;
using Eigen::Vector3d;
using Eigen::VectorXd;

double percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  // Nearest rank: the smallest value with at least p of the sample at or below it.
  const double rank = std::ceil(p * static_cast<double>(values.size()));
  const std::size_t index = static_cast<std::size_t>(std::max(1.0, rank)) - 1;
  return values[std::min(index, values.size() - 1)];
}

namespace {

// Cubic Hermite position between (p0, v0) at 0 and (p1, v1) at dt: the GP posterior mean of
// the constant-velocity prior (Qc cancels), used to sample the executed motion.
Vector3d hermite(const Vector3d& p0, const Vector3d& v0, const Vector3d& p1, const Vector3d& v1,
                 double s, double dt) {
  const double s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * dt * v0 + (-2 * s3 + 3 * s2) * p1 +
         (s3 - s2) * dt * v1;
}

// The point at arc length `length` along a polyline (its end if shorter).
Vector3d alongPolyline(const std::vector<Vector3d>& pts, double length) {
  if (pts.empty()) return Vector3d::Zero();
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const double seg = (pts[i + 1] - pts[i]).norm();
    if (length <= seg)
      return seg > 0 ? Vector3d(pts[i] + (length / seg) * (pts[i + 1] - pts[i])) : pts[i];
    length -= seg;
  }
  return pts.back();
}

Vector3d noise(util::Rng& rng, double sigma, int d) {
  Vector3d n = Vector3d::Zero();
  for (int k = 0; k < d; ++k) n[k] = sigma * rng.gaussian();
  return n;
}

}  // namespace

EpisodeResult runEpisode(std::shared_ptr<const scene::Scene> sc, const EpisodeOptions& options) {
  if (!sc) throw std::invalid_argument("runEpisode: no scene");
  if (!(options.budget > 0)) throw std::invalid_argument("runEpisode: budget must be > 0");
  if (options.samples_per_step < 1) {
    throw std::invalid_argument("runEpisode: samples_per_step must be >= 1");
  }
  const int d = sc->dimension();
  const double dt = sc->horizon.dt;
  const int steps = sc->horizon.layers();
  const double radius = sc->robot.radius;
  const double tolerance = options.goal_tolerance > 0 ? options.goal_tolerance : radius;

  auto dyn = std::make_shared<scene::DynamicScene>(sc, options.run);
  const ob::SpaceInformationPtr si = ompl_bridge::makeSpaceInformation(dyn);
  ob::PlannerPtr planner = planners::allocatePlanner(options.planner, si);
  planners::applyParameters(*planner, options.parameters);
  auto* graph_planner = dynamic_cast<planners::GraphPlanner*>(planner.get());
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<> start_state(si), goal_state(si);
  ompl_bridge::fromPosition(sc->start, d, start_state.get());
  ompl_bridge::fromPosition(sc->goal, d, goal_state.get());
  pdef->setStartAndGoalStates(start_state, goal_state, 0.05);
  planner->setProblemDefinition(pdef);
  planner->setup();

  // Noise has its own stream, separate from the obstacles', so every planner of run r sees the
  // same noise sequence as long as it takes the same number of steps.
  util::Rng rng(util::mixSeed(sc->seed, options.run, 0x6E015E));
  const scene::SceneDistance truth(*dyn);  // true poses at any time

  EpisodeResult result;
  result.scene = sc->name;
  result.planner = options.planner;
  result.run = options.run;
  EpisodeMetrics& m = result.metrics;
  m.min_clearance = std::numeric_limits<double>::infinity();

  Vector3d position = sc->start;  // true state
  Vector3d velocity = Vector3d::Zero();
  Vector3d measured = position;  // the start is known exactly
  std::vector<Vector3d> travelled{position};
  std::vector<double> step_ms;
  std::vector<Eigen::Vector2d> centres(sc->obstacles.size());
  std::vector<Eigen::Vector2d> previous_full;  // last step's executed prefix + plan
  int collided_samples = 0, total_samples = 0;
  ob::ScopedState<> start(si);
  // A planner that fails with an error (not a timeout, not an approximate answer) this many
  // steps in a row will not recover: the episode stops with that error instead of printing it
  // once per step for the rest of the horizon.
  constexpr int kMaxErrorSteps = 3;
  int error_steps = 0;

  for (int step = 0; step < steps; ++step) {
    const double t = dyn->time();
    // ---- plan from the measured state -------------------------------------------------
    ompl_bridge::fromPosition(measured, d, start.get());
    pdef->clearStartStates();
    pdef->addStartState(start);
    pdef->clearSolutionPaths();
    if (!graph_planner) planner->clear();  // sampling planners replan from scratch
    const auto t0 = std::chrono::steady_clock::now();
    const ob::PlannerStatus status =
        planner->solve(ob::timedPlannerTerminationCondition(options.budget));
    const bool error = status == ob::PlannerStatus::ABORT || status == ob::PlannerStatus::CRASH;
    error_steps = error ? error_steps + 1 : 0;
    if (error_steps == kMaxErrorSteps) {
      throw std::runtime_error("planner " + options.planner + " failed " +
                               std::to_string(kMaxErrorSteps) + " steps in a row (status '" +
                               status.asString() + "', last at t = " + std::to_string(t) +
                               " s); episode stopped");
    }
    if (!graph_planner && pdef->hasSolution()) {
      // As SimpleSetup would: shortcut the raw tree path with what is left of the budget, so a
      // sampling planner is followed along a sensible path rather than its tree's zig-zags.
      if (auto path = std::dynamic_pointer_cast<og::PathGeometric>(pdef->getSolutionPath())) {
        const double used =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        og::PathSimplifier simplifier(si);
        simplifier.simplify(
            *path, ob::timedPlannerTerminationCondition(std::max(0.0, options.budget - used)));
      }
    }
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (step == 0)
      m.time_first_ms = ms;
    else
      step_ms.push_back(ms);

    StepRecord record;
    record.time = t;
    record.measured = measured;
    record.compute_ms = ms;
    record.plan_feasible = status == ob::PlannerStatus::EXACT_SOLUTION;
    if (!record.plan_feasible) ++m.infeasible_steps;

    // ---- the commanded motion over this step --------------------------------------------
    Vector3d target = position, target_velocity = Vector3d::Zero();
    std::vector<Vector3d> plan;
    if (graph_planner && !graph_planner->lastPathStates().empty()) {
      const auto& states = graph_planner->lastPathStates();
      const auto& times = graph_planner->lastPathTimes();
      std::size_t k = 0;
      while (k + 1 < times.size() && times[k] < dt - 1e-9) ++k;
      target.setZero();
      target.head(d) = states[k].head(d);
      target_velocity.setZero();
      target_velocity.head(d) = states[k].segment(d, d);
      for (const auto& x : states) {
        Vector3d p = Vector3d::Zero();
        p.head(d) = x.head(d);
        plan.push_back(p);
      }
    } else if (!graph_planner && pdef->hasSolution()) {
      const auto path = std::dynamic_pointer_cast<og::PathGeometric>(pdef->getSolutionPath());
      if (path) {
        for (std::size_t i = 0; i < path->getStateCount(); ++i) {
          plan.push_back(ompl_bridge::toPosition(path->getState(i), d));
        }
        // Follow the path at maximum speed for one step, from where the robot really is.
        target = position + (alongPolyline(plan, sc->robot.max_speed * dt) - measured);
        target_velocity = (target - position) / dt;
      }
    }
    const Vector3d executed_end = target + noise(rng, sc->noise.execution, d);

    // ---- execute and check finely in time against the true moving obstacles -------------
    for (int i = 0; i < options.samples_per_step; ++i) {
      const double s = static_cast<double>(i) / options.samples_per_step;
      Vector3d p;
      if (graph_planner) {
        p = hermite(position, velocity, executed_end, target_velocity, s, dt);
      } else {
        // Sampling planners: along the followed polyline, the noise blended in linearly.
        const Vector3d along =
            plan.empty() ? position
                         : Vector3d(position +
                                    (alongPolyline(plan, sc->robot.max_speed * dt * s) - measured));
        p = along + s * (executed_end - target);
      }
      const double clearance = truth.minDistance(p, t + s * dt) - radius;
      const bool hit = clearance < 0.0 || !sc->workspace.contains(p);
      m.min_clearance = std::min(m.min_clearance, sc->workspace.contains(p) ? clearance : -1.0);
      collided_samples += hit ? 1 : 0;
      ++total_samples;
      if (!result.executed.empty()) m.distance += (p - result.executed.back()).norm();
      result.executed.push_back(p);
      result.executed_times.push_back(t + s * dt);
      result.executed_in_collision.push_back(hit ? 1 : 0);
    }

    // ---- homotopy class of executed prefix + plan (2D) ----------------------------------
    // A switch is a change of the route's class with respect to the obstacles as they are now:
    // this step's full path and the previous step's are both read against this instant's
    // obstacle centres, so an obstacle merely moving past does not count as a switch.
    if (d == 2) {
      for (std::size_t i = 0; i < centres.size(); ++i) centres[i] = dyn->position(i, t).head<2>();
      std::vector<Eigen::Vector2d> full;
      for (const auto& p : travelled) full.push_back(p.head<2>());
      for (const auto& p : plan) full.push_back(p.head<2>());
      full.push_back(sc->goal.head<2>());
      const homotopy::Word word = homotopy::signature(full, centres);
      record.signature = homotopy::toString(word);
      if (step > 0 && word != homotopy::signature(previous_full, centres)) {
        record.homotopy_switch = true;
        ++m.homotopy_switches;
      }
      previous_full = std::move(full);
    }
    if (options.record) {
      record.plan = plan;
      if (graph_planner && graph_planner->trajectoryGraph()) {
        const auto& g = *graph_planner->trajectoryGraph();
        for (const auto& edge : g.topology().edges()) {
          if (!edge.alive) continue;
          graph::GraphPath single;
          single.nodes = {edge.from, edge.to};
          std::vector<Vector3d> poly;
          for (const auto& x : g.densePath(single, 3)) {
            Vector3d p = Vector3d::Zero();
            p.head(d) = x.head(d);
            poly.push_back(p);
          }
          record.graph_edges.push_back(std::move(poly));
        }
      }
      result.steps.push_back(std::move(record));
    }

    // ---- the world moves on --------------------------------------------------------------
    dyn->advance(dt);
    position = executed_end;
    velocity = target_velocity;
    travelled.push_back(position);
    measured = position + noise(rng, sc->noise.localization, d);
    ++m.steps;
    if (m.time_to_goal < 0 && (position - sc->goal).norm() <= tolerance) {
      m.time_to_goal = dyn->time();
    }
  }
  // The final point, checked at the horizon.
  {
    const double clearance = truth.minDistance(position, dyn->time()) - radius;
    const bool hit = clearance < 0.0 || !sc->workspace.contains(position);
    m.min_clearance = std::min(m.min_clearance, clearance);
    collided_samples += hit ? 1 : 0;
    ++total_samples;
    if (!result.executed.empty()) m.distance += (position - result.executed.back()).norm();
    result.executed.push_back(position);
    result.executed_times.push_back(dyn->time());
    result.executed_in_collision.push_back(hit ? 1 : 0);
  }
  m.collided = collided_samples > 0;
  m.collision_intensity = 100.0 * collided_samples / std::max(1, total_samples);
  m.final_goal_distance = (position - sc->goal).norm();
  m.reached_goal = m.final_goal_distance <= tolerance;
  m.success = m.reached_goal && !m.collided;
  m.time_step_median_ms = percentile(step_ms, 0.5);
  m.time_step_p95_ms = percentile(step_ms, 0.95);
  m.step_times_ms = std::move(step_ms);
  return result;
}

}  // namespace posh::online
