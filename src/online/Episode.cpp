#include "posh/online/Episode.h"

#include "posh/online/EpisodeSteps.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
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
#include "posh/planners/ORCA.h"
#include "posh/planners/PlannerRegistry.h"
#include "posh/util/Limits.h"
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

// The graph's alive edges as polylines, for pictures.
std::vector<std::vector<Vector3d>> graphEdges(const graph::TrajectoryGraph& g, int d) {
  std::vector<std::vector<Vector3d>> edges;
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
    edges.push_back(std::move(poly));
  }
  return edges;
}

// Homotopy class of executed prefix + plan (2D). A switch is a change of the route's class with
// respect to the obstacles as they are now: this step's full path and the previous step's are
// both read against this instant's obstacle centres, so an obstacle merely moving past does not
// count as a switch.
//
// Both paths share the executed prefix up to the previous step's position, and words are
// reduced words of a free group: w(P X) == w(P Y) exactly when w(X) == w(Y). So the switch test
// reads only the two tails from that position (the previous plan, and the last executed
// segment with this plan), a cost that does not grow with the distance travelled; the full
// word, O(travelled x obstacles), is made only for a recorded step's signature.
class HomotopyTracker {
 public:
  explicit HomotopyTracker(std::size_t obstacles) : centres_(obstacles) {}

  // Sets record.homotopy_switch, and record.signature when `full_signature`; true on a switch.
  bool update(const scene::DynamicScene& dyn, double t, const std::vector<Vector3d>& travelled,
              const std::vector<Vector3d>& plan, const Vector3d& goal, bool first,
              bool full_signature, StepRecord& record) {
    for (std::size_t i = 0; i < centres_.size(); ++i) centres_[i] = dyn.position(i, t).head<2>();
    // This step's tail: from the previous step's position (the common prefix's end) on.
    tail_.clear();
    if (!first && travelled.size() >= 2) tail_.push_back(travelled[travelled.size() - 2].head<2>());
    tail_.push_back(travelled.back().head<2>());
    for (const auto& p : plan) tail_.push_back(p.head<2>());
    tail_.push_back(goal.head<2>());
    const bool switched =
        !first && homotopy::signature(tail_, centres_) != homotopy::signature(previous_, centres_);
    record.homotopy_switch = switched;
    if (full_signature) {
      std::vector<Eigen::Vector2d> full;
      for (const auto& p : travelled) full.push_back(p.head<2>());
      for (const auto& p : plan) full.push_back(p.head<2>());
      full.push_back(goal.head<2>());
      record.signature = homotopy::toString(homotopy::signature(full, centres_));
    }
    // The previous tail for the next step: from this step's position on.
    previous_.clear();
    previous_.push_back(travelled.back().head<2>());
    for (const auto& p : plan) previous_.push_back(p.head<2>());
    previous_.push_back(goal.head<2>());
    return switched;
  }

 private:
  std::vector<Eigen::Vector2d> centres_;
  std::vector<Eigen::Vector2d> tail_;      // this step's path from the previous position
  std::vector<Eigen::Vector2d> previous_;  // last step's path from its position
};

}  // namespace

// ---- the parts of a step ----------------------------------------------------------------

namespace steps {

PlanOutcome planStep(ob::Planner& planner, ob::ProblemDefinition& pdef, const Vector3d& measured,
                     int dimension, double budget_s, bool graph_planner) {
  const ob::SpaceInformationPtr& si = pdef.getSpaceInformation();
  // A graph planner steps its graph to where the robot is (the scene has advanced already);
  // the same position then becomes the problem's start, so solve() keeps the stepped graph.
  auto* graph = graph_planner ? dynamic_cast<planners::GraphPlanner*>(&planner) : nullptr;
  if (graph && graph->canCommitStep()) graph->commitStep(measured.head(dimension));
  ob::ScopedState<> start(si);
  ompl_bridge::fromPosition(measured, dimension, start.get());
  pdef.clearStartStates();
  pdef.addStartState(start);
  pdef.clearSolutionPaths();
  auto* orca = dynamic_cast<planners::ORCA*>(&planner);
  // Sampling planners replan from scratch; ORCA keeps the velocity it moves at.
  if (!graph_planner && !orca) planner.clear();
  const auto t0 = std::chrono::steady_clock::now();
  PlanOutcome out;
  out.status = planner.solve(ob::timedPlannerTerminationCondition(budget_s));
  if (!graph_planner && pdef.hasSolution()) {
    // As SimpleSetup would: shortcut the raw tree path with what is left of the budget, so a
    // sampling planner is followed along a sensible path rather than its tree's zig-zags.
    if (auto path = std::dynamic_pointer_cast<og::PathGeometric>(pdef.getSolutionPath())) {
      const double used =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      og::PathSimplifier simplifier(si);
      simplifier.simplify(*path,
                          ob::timedPlannerTerminationCondition(std::max(0.0, budget_s - used)));
    }
  }
  out.compute_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  out.feasible = graph  ? graph->lastPathFeasible()
                 : orca ? orca->lastStepFeasible()
                        : out.status == ob::PlannerStatus::EXACT_SOLUTION;
  return out;
}

Motion graphMotion(const planners::GraphPlanner& planner, int d, double dt,
                   const Vector3d& position, double max_speed) {
  Motion m;
  m.kind = Motion::Kind::Hermite;
  m.target = position;
  if (planner.lastPathStates().empty()) return m;
  const VectorXd x = planner.plannedStateAt(dt);
  m.target.setZero();
  m.target.head(d) = x.head(d);
  m.target_velocity.head(d) = x.segment(d, d);
  const double reach = max_speed * dt;
  const double step = (m.target - position).norm();
  if (step > reach) m.target = position + (m.target - position) * (reach / step);
  const double speed = m.target_velocity.norm();
  if (speed > max_speed) m.target_velocity *= max_speed / speed;
  for (const auto& state : planner.lastPathStates()) {
    Vector3d p = Vector3d::Zero();
    p.head(d) = state.head(d);
    m.plan.push_back(p);
  }
  return m;
}

Motion polylineMotion(std::vector<Vector3d> plan, const Vector3d& position,
                      const Vector3d& measured, double max_speed, double dt) {
  Motion m;
  m.kind = Motion::Kind::Polyline;
  m.plan = std::move(plan);
  m.target = position;
  if (m.plan.empty()) return m;
  // Follow the path at maximum speed for one step, from where the robot really is.
  m.target = position + (alongPolyline(m.plan, max_speed * dt) - measured);
  m.target_velocity = (m.target - position) / dt;
  return m;
}

Fallback plannerFallback(const ob::Planner& planner) {
  std::string value;
  if (!planner.params().hasParam("fallback") || !planner.params().getParam("fallback", value)) {
    return Fallback::None;
  }
  if (value == "brake") return Fallback::Brake;
  if (value == "evade") return Fallback::Evade;
  if (value == "orca") return Fallback::Orca;
  return Fallback::None;
}

double plannerNumber(const ob::Planner& planner, const std::string& name) {
  std::string value;
  if (!planner.params().hasParam(name) || !planner.params().getParam(name, value)) return 0.0;
  // The planner checked the value when it was set; a value that does not parse is 0.
  try {
    return std::max(0.0, std::stod(value));
  } catch (const std::exception&) {
    return 0.0;
  }
}

double plannerPredictionWindow(const ob::Planner& planner) {
  return plannerNumber(planner, "prediction_window");
}

Motion brakeMotion(const Vector3d& position) {
  Motion m;
  m.kind = Motion::Kind::Hermite;
  m.target = position;
  m.target_velocity.setZero();
  return m;
}

Motion evadeMotion(const scene::SceneDistance& predicted, const scene::Scene& sc,
                   const Vector3d& position, const Vector3d& measured, double time, double dt,
                   double max_speed) {
  // Sub-steps of the ascent: the gradient of the nearest obstacle turns as the robot moves
  // away from it and towards others.
  constexpr int kSubsteps = 4;
  const int d = sc.dimension();
  const double r = sc.robot.radius;
  Vector3d x = measured;
  for (int k = 1; k <= kSubsteps; ++k) {
    scene::ObstacleDistance nearest;
    const double dist = predicted.minDistance(x, time + dt * k / kSubsteps, &nearest);
    if (!std::isfinite(dist)) break;
    Vector3d g = nearest.gradient;
    if (d == 2) g.z() = 0.0;
    const double n = g.norm();
    if (!(n > 0.0)) break;
    x += (max_speed * dt / kSubsteps / n) * g;
    for (int a = 0; a < d; ++a) {
      const double lo = sc.workspace.lower[a] + r, hi = sc.workspace.upper[a] - r;
      x[a] = lo <= hi ? std::clamp(x[a], lo, hi) : 0.5 * (lo + hi);
    }
  }
  Motion m = brakeMotion(position + (x - measured));
  return m;
}

Motion evadeAmong(const scene::SceneDistance& predicted, const scene::Scene& sc,
                  const Vector3d& position, const Vector3d& measured, const Vector3d& velocity,
                  double time, double dt, double max_speed, int samples, int directions) {
  Motion best = evadeMotion(predicted, sc, position, measured, time, dt, max_speed);
  if (directions <= 0) return best;
  const auto clearance = [&](const Motion& m) {
    return predictedClearance(m, predicted, sc, measured, velocity, time, dt, max_speed, samples);
  };
  double best_clearance = clearance(best);
  const int d = sc.dimension();
  const double r = sc.robot.radius;
  const auto consider = [&](const Vector3d& offset) {
    const Vector3d x = measured + offset;
    for (int a = 0; a < d; ++a) {
      if (x[a] < sc.workspace.lower[a] + r || x[a] > sc.workspace.upper[a] - r) return;
    }
    Motion m = brakeMotion(position + offset);
    const double c = clearance(m);
    if (c > best_clearance) {
      best_clearance = c;
      best = m;
    }
  };
  consider(Vector3d::Zero());  // stay
  // In the plane (2D, and the horizontal plane in 3D).
  for (const double reach : {0.5 * max_speed * dt, max_speed * dt}) {
    for (int k = 0; k < directions; ++k) {
      const double a = 2.0 * M_PI * k / directions;
      consider(Vector3d(reach * std::cos(a), reach * std::sin(a), 0.0));
    }
  }
  return best;
}

double predictedClearance(const Motion& motion, const scene::SceneDistance& predicted,
                          const scene::Scene& sc, const Vector3d& measured,
                          const Vector3d& velocity, double time, double dt, double max_speed,
                          int samples) {
  const double r = sc.robot.radius;
  double clearance = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= samples; ++i) {
    const double s = static_cast<double>(i) / samples;
    const Vector3d p =
        motionSample(motion, measured, velocity, measured, motion.target, s, dt, max_speed);
    clearance = std::min(clearance, predicted.minDistance(p, time + s * dt) - r);
  }
  const Vector3d next = motion.target + motion.target_velocity * dt;
  clearance = std::min(clearance, predicted.minDistance(next, time + 2.0 * dt) - r);
  return clearance;
}

bool fallbackWins(bool plan_feasible, double plan_clearance, double fallback_clearance,
                  double margin) {
  return !plan_feasible && plan_clearance < margin && fallback_clearance > plan_clearance;
}

Vector3d motionSample(const Motion& motion, const Vector3d& position, const Vector3d& velocity,
                      const Vector3d& measured, const Vector3d& executed_end, double s, double dt,
                      double max_speed) {
  if (motion.kind == Motion::Kind::Hermite) {
    return hermite(position, velocity, executed_end, motion.target_velocity, s, dt);
  }
  // Along the followed polyline, the noise blended in linearly.
  const Vector3d along =
      motion.plan.empty()
          ? position
          : Vector3d(position + (alongPolyline(motion.plan, max_speed * dt * s) - measured));
  return along + s * (executed_end - motion.target);
}

SampleCheck checkSample(const scene::SceneDistance& truth, const scene::Scene& sc,
                        const Vector3d& p, double time, double observed) {
  SampleCheck c;
  const bool inside = sc.workspace.contains(p);
  scene::ObstacleDistance nearest;
  const double clearance = truth.minDistance(p, time, &nearest) - sc.robot.radius;
  c.hit = clearance < 0.0 || !inside;
  c.clearance = inside ? clearance : -1.0;
  c.unseen = inside && clearance < 0.0 && nearest.obstacle < sc.obstacles.size() &&
             !sc.obstacles[nearest.obstacle].motion.presentAt(observed);
  return c;
}

void SampleTally::add(const Vector3d& p, double time, const SampleCheck& check,
                      EpisodeResult& result) {
  min_clearance_ = std::min(min_clearance_, check.clearance);
  if (check.hit && collided_ == 0) first_hit_unseen_ = check.unseen;
  collided_ += check.hit ? 1 : 0;
  ++total_;
  if (!result.executed.empty()) distance_ += (p - result.executed.back()).norm();
  result.executed.push_back(p);
  result.executed_times.push_back(time);
  result.executed_in_collision.push_back(check.hit ? 1 : 0);
}

void SampleTally::finish(EpisodeMetrics& m) const {
  m.min_clearance = min_clearance_;
  m.distance = distance_;
  m.collided = collided_ > 0;
  m.collided_unseen = m.collided && first_hit_unseen_;
  m.collision_intensity = 100.0 * collided_ / std::max(1, total_);
}

void finishMetrics(EpisodeMetrics& m, const Vector3d& final_position, const Vector3d& goal,
                   double tolerance, std::vector<double> step_ms) {
  m.final_goal_distance = (final_position - goal).norm();
  m.reached_goal = m.final_goal_distance <= tolerance;
  m.success = m.reached_goal && !m.collided;
  m.time_step_median_ms = percentile(step_ms, 0.5);
  m.time_step_p95_ms = percentile(step_ms, 0.95);
  m.step_times_ms = std::move(step_ms);
}

}  // namespace steps

// ---- the episode ----------------------------------------------------------------------------

namespace {
// Salt of the execution-noise stream (util::mixSeed), so it differs from the obstacles' stream
// of the same scene seed and run. Changing it changes every benchmark table.
constexpr std::uint64_t kExecutionNoiseStream = 0x6E015E;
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
  const double max_speed = sc->robot.max_speed;
  const double tolerance = options.goal_tolerance > 0 ? options.goal_tolerance : sc->robot.radius;

  auto dyn = std::make_shared<scene::DynamicScene>(sc, options.run);
  const ob::SpaceInformationPtr si = ompl_bridge::makeSpaceInformation(dyn);
  ob::PlannerPtr planner = planners::allocatePlanner(options.planner, si);
  planners::applyParameters(*planner, options.parameters);
  const auto* graph_planner = dynamic_cast<const planners::GraphPlanner*>(planner.get());
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<> start_state(si), goal_state(si);
  ompl_bridge::fromPosition(sc->start, d, start_state.get());
  ompl_bridge::fromPosition(sc->goal, d, goal_state.get());
  pdef->setStartAndGoalStates(start_state, goal_state, posh::util::kGoalThreshold);
  // A robot that starts in collision has nothing to plan from: every planner would answer
  // INVALID_START at every step, one error line each, and the episode would run its horizon out.
  if (!si->isValid(start_state.get())) {
    const double clearance = si->getStateValidityChecker()->clearance(start_state.get());
    throw std::invalid_argument("scene " + sc->name + ": the start is in collision at t = 0 " +
                                "(clearance " + std::to_string(clearance) +
                                " m, robot radius included); no episode to run");
  }
  planner->setProblemDefinition(pdef);
  planner->setup();
  // Stepped every control step from the first: a receding horizon's window from t = 0.
  if (auto* graph = dynamic_cast<planners::GraphPlanner*>(planner.get())) graph->setOnline(true);

  // Noise has its own stream, separate from the obstacles', so every planner of run r sees the
  // same noise sequence as long as it takes the same number of steps.
  util::Rng rng(util::mixSeed(sc->seed, options.run, kExecutionNoiseStream));
  const scene::SceneDistance truth(*dyn);  // true poses at any time
  // What the step rule's fallback may know: the obstacles predicted from what was observed up
  // to now, as the planner's own constant-velocity prediction sees them.
  const steps::Fallback fallback = steps::plannerFallback(*planner);
  const double fallback_margin = steps::plannerNumber(*planner, "fallback_margin");
  const int evade_directions =
      static_cast<int>(std::lround(steps::plannerNumber(*planner, "evade_directions")));
  scene::SceneDistanceOptions predicted_options;
  predicted_options.poses = scene::SceneDistanceOptions::Poses::Predicted;
  predicted_options.history_window = steps::plannerPredictionWindow(*planner);
  const scene::SceneDistance predicted(*dyn, predicted_options);
  // fallback = orca: ORCA's choice at the scene's time, with the planner's safety distance.
  std::unique_ptr<planners::OrcaStep> orca_fallback;
  planners::OrcaSettings orca_settings;
  if (fallback == steps::Fallback::Orca && d == 2) {
    orca_fallback = std::make_unique<planners::OrcaStep>(*dyn, sc->workspace.lower.head<2>(),
                                                         sc->workspace.upper.head<2>());
    orca_settings.safety_distance = steps::plannerNumber(*planner, "safety_distance");
  }

  EpisodeResult result;
  result.scene = sc->name;
  result.planner = options.planner;
  result.run = options.run;
  EpisodeMetrics& m = result.metrics;
  steps::SampleTally tally;
  HomotopyTracker homotopy(sc->obstacles.size());

  Vector3d position = sc->start;  // true state
  Vector3d velocity = Vector3d::Zero();
  Vector3d measured = position;  // the start is known exactly
  std::vector<Vector3d> travelled{position};
  std::vector<double> step_ms;
  // A planner that fails with an error (not a timeout, not an approximate answer) this many
  // steps in a row will not recover: the episode stops with that error instead of printing it
  // once per step for the rest of the horizon.
  constexpr int kMaxErrorSteps = 3;
  int error_steps = 0;

  for (int step = 0; step < steps; ++step) {
    const double t = dyn->time();
    const steps::PlanOutcome planned =
        steps::planStep(*planner, *pdef, measured, d, options.budget, graph_planner != nullptr);
    const bool error =
        planned.status == ob::PlannerStatus::ABORT || planned.status == ob::PlannerStatus::CRASH;
    error_steps = error ? error_steps + 1 : 0;
    if (error_steps == kMaxErrorSteps) {
      throw std::runtime_error("planner " + options.planner + " failed " +
                               std::to_string(kMaxErrorSteps) + " steps in a row (status '" +
                               planned.status.asString() + "', last at t = " + std::to_string(t) +
                               " s); episode stopped");
    }
    if (step == 0)
      m.time_first_ms = planned.compute_ms;
    else
      step_ms.push_back(planned.compute_ms);

    StepRecord record;
    record.time = t;
    record.measured = measured;
    record.compute_ms = planned.compute_ms;
    record.plan_feasible = planned.feasible;
    if (!record.plan_feasible) ++m.infeasible_steps;
    if (graph_planner) {
      const graph::ClassStats& classes = graph_planner->classStats();
      record.classes = classes.classes;
      record.classes_available = classes.available;
      record.chains_grown = classes.grown;
      record.rescued = classes.rescued;
      if (classes.rescued) ++m.rescue_steps;
    }

    steps::Motion motion;
    if (graph_planner) {
      motion = steps::graphMotion(*graph_planner, d, dt, position, max_speed);
    } else {
      std::vector<Vector3d> plan;
      if (auto path = pdef->hasSolution()
                          ? std::dynamic_pointer_cast<og::PathGeometric>(pdef->getSolutionPath())
                          : nullptr) {
        for (std::size_t i = 0; i < path->getStateCount(); ++i) {
          plan.push_back(ompl_bridge::toPosition(path->getState(i), d));
        }
      }
      motion = steps::polylineMotion(std::move(plan), position, measured, max_speed, dt);
    }
    // Not the infeasible plan blindly: its step against the fallback's, under prediction.
    if (!planned.feasible && fallback != steps::Fallback::None) {
      const int n = options.samples_per_step;
      steps::Motion alternative;
      if (fallback == steps::Fallback::Brake) {
        alternative = steps::brakeMotion(position);
      } else if (fallback == steps::Fallback::Orca && orca_fallback) {
        // The plan's step as the preferred velocity: ORCA keeps the plan's way where it can.
        const Vector3d preferred = (motion.target - position) / dt;
        const solver::VelocityChoice choice = orca_fallback->choose(
            measured.head<2>(), velocity.head<2>(), preferred.head<2>(), orca_settings);
        alternative = steps::brakeMotion(position);
        alternative.target.head<2>() += choice.velocity * dt;
        alternative.target_velocity.head<2>() = choice.velocity;
      } else {
        alternative = steps::evadeAmong(predicted, *sc, position, measured, velocity, t, dt,
                                        max_speed, n, evade_directions);
      }
      const double plan_clearance = steps::predictedClearance(motion, predicted, *sc, measured,
                                                              velocity, t, dt, max_speed, n);
      const double alternative_clearance = steps::predictedClearance(
          alternative, predicted, *sc, measured, velocity, t, dt, max_speed, n);
      if (steps::fallbackWins(planned.feasible, plan_clearance, alternative_clearance,
                              fallback_margin)) {
        alternative.plan = std::move(motion.plan);  // recorded as what the planner proposed
        motion = std::move(alternative);
        record.fallback = true;
        ++m.fallback_steps;
      }
    }
    const Vector3d executed_end = motion.target + noise(rng, sc->noise.execution, d);

    // Execute, checking finely in time against the true moving obstacles.
    for (int i = 0; i < options.samples_per_step; ++i) {
      const double s = static_cast<double>(i) / options.samples_per_step;
      const Vector3d p =
          steps::motionSample(motion, position, velocity, measured, executed_end, s, dt, max_speed);
      tally.add(p, t + s * dt, steps::checkSample(truth, *sc, p, t + s * dt, t), result);
    }

    if (d == 2 && homotopy.update(*dyn, t, travelled, motion.plan, sc->goal, step == 0,
                                  options.record, record)) {
      ++m.homotopy_switches;
    }
    if (options.record) {
      record.plan = motion.plan;
      if (graph_planner && graph_planner->trajectoryGraph()) {
        record.graph_edges = graphEdges(*graph_planner->trajectoryGraph(), d);
      }
      result.steps.push_back(std::move(record));
    }

    // The world moves on.
    dyn->advance(dt);
    position = executed_end;
    velocity = motion.target_velocity;
    travelled.push_back(position);
    measured = position + noise(rng, sc->noise.localization, d);
    ++m.steps;
    if (m.time_to_goal < 0 && (position - sc->goal).norm() <= tolerance) {
      m.time_to_goal = dyn->time();
    }
  }
  // The final point, checked at the horizon like every other sample (of the last step).
  tally.add(position, dyn->time(),
            steps::checkSample(truth, *sc, position, dyn->time(), dyn->time() - dt), result);
  tally.finish(m);
  steps::finishMetrics(m, position, sc->goal, tolerance, std::move(step_ms));
  return result;
}

}  // namespace posh::online
