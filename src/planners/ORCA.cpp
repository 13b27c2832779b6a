#include "posh/planners/ORCA.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include <ompl/base/PlannerData.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>

#include "posh/ompl_bridge/OmplScene.h"
#include "posh/scene/SceneDistance.h"
#include "posh/scene/SpaceTimeHints.h"
#include "posh/solver/VelocityProgram.h"

namespace posh::planners {

namespace ob = ompl::base;
namespace og = ompl::geometric;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

// A parameter: its settings field and range, the one source of its check and of its OMPL range
// suggestion.
struct Range {
  const char* name;
  double OrcaSettings::*field;
  double lo, hi;
  bool lo_open;  // lo itself is outside
  const char* suggestion;

  void check(double v) const {
    if (!std::isfinite(v) || v > hi || (lo_open ? v <= lo : v < lo)) {
      std::ostringstream s;
      s << name << " must be in " << (lo_open ? "(" : "[") << lo << ", " << hi << "], not " << v;
      throw std::invalid_argument(s.str());
    }
  }
};

constexpr Range kParameters[] = {
    {"safety_distance", &OrcaSettings::safety_distance, 0.0, 10.0, false, "0.:0.05:10."},
    {"time_horizon", &OrcaSettings::time_horizon, 0.0, 60.0, true, "0.1:0.1:60."},
    {"static_time_horizon", &OrcaSettings::static_time_horizon, 0.0, 60.0, true, "0.1:0.1:60."},
    {"neighbor_distance", &OrcaSettings::neighbor_distance, 0.0, 1000.0, true, "0.1:0.5:1000."},
    {"responsibility", &OrcaSettings::responsibility, 0.0, 1.0, true, "0.05:0.05:1."},
};

// The occupancy map's walls have no bounding disc: the disc tangent at their nearest point is
// this large, a tangent line within the robot's reach. [m]
constexpr double kMapDiscRadius = 1000.0;

}  // namespace

struct ORCA::World {
  const scene::DynamicScene* scene = nullptr;
  std::unique_ptr<OrcaStep> step;
  double dt = 0.0, max_speed = 0.0;                         // [s], [m/s]
  Vector2d from = Vector2d::Zero(), to = Vector2d::Zero();  // the last step [m]
  bool has_step = false;
  const ob::Goal* sampled_goal_of = nullptr;  // the sampleable goal region sampled_goal is of
  Vector2d sampled_goal = Vector2d::Zero();
};

OrcaStep::OrcaStep(const scene::DynamicScene& scene, const Vector2d& lower, const Vector2d& upper)
    : scene_(scene),
      distance_(std::make_unique<scene::SceneDistance>(scene)),
      static_obstacles_(scene::motionHints(scene.scene()).static_obstacles),
      lower_(lower),
      upper_(upper) {
  static_obstacles_.resize(scene.scene().obstacles.size() + 1, 1);  // the map
}

OrcaStep::~OrcaStep() = default;

bool OrcaStep::staticObstacleCovers(const Vector2d& p) {
  const double radius = scene_.scene().robot.radius;
  distance_->distances(Vector3d(p.x(), p.y(), 0.0), radius, scene_.time(), near_);
  for (const auto& o : near_) {
    const std::size_t i = std::min(o.obstacle, static_obstacles_.size() - 1);
    if (o.distance < radius && static_obstacles_[i] != 0) return true;
  }
  return false;
}

solver::VelocityChoice OrcaStep::choose(const Vector2d& p, const Vector2d& own,
                                        const Vector2d& preferred, const OrcaSettings& settings) {
  const scene::Scene& sc = scene_.scene();
  const double dt = sc.horizon.dt, radius = sc.robot.radius;
  hard_.clear();
  soft_.clear();
  // The workspace: no step leaves it.
  for (int a = 0; a < 2; ++a) {
    solver::HalfPlane low, high;
    low.normal = Vector2d::Unit(a);
    low.point = -((p[a] - lower_[a] - radius) / dt) * Vector2d::Unit(a);
    high.normal = -Vector2d::Unit(a);
    high.point = ((upper_[a] - radius - p[a]) / dt) * Vector2d::Unit(a);
    hard_.push_back(low);
    hard_.push_back(high);
  }
  const double now = scene_.time();
  distance_->distances(Vector3d(p.x(), p.y(), 0.0), radius + settings.neighbor_distance, now,
                       near_);
  for (const auto& o : near_) {
    const Vector2d away = o.gradient.head<2>();
    const double length = away.norm();
    if (!(length > 0.0)) continue;
    const bool is_map = o.obstacle >= sc.obstacles.size();
    const bool is_static = is_map || static_obstacles_[o.obstacle] != 0;
    const double disc = is_map ? kMapDiscRadius : sc.obstacles[o.obstacle].shape.boundingRadius();
    // The disc of the obstacle's bounding radius touching its nearest surface point.
    const Vector2d relative = -(away / length) * (o.distance + disc);
    const Vector2d velocity =
        is_static ? Vector2d(0, 0)
                  : Vector2d(scene::observedMotion(scene_, o.obstacle, 0.0).velocity.head<2>());
    const double combined = radius + disc + settings.safety_distance;
    const solver::HalfPlane h =
        solver::orcaHalfPlane(relative, own, velocity, combined,
                              is_static ? settings.static_time_horizon : settings.time_horizon, dt,
                              is_static ? 1.0 : settings.responsibility);
    (is_static ? hard_ : soft_).push_back(h);
  }
  const std::size_t hard = hard_.size();
  hard_.insert(hard_.end(), soft_.begin(), soft_.end());
  return solver::nearestVelocity(hard_, hard, preferred, sc.robot.max_speed);
}

ORCA::ORCA(const ob::SpaceInformationPtr& si) : ob::Planner(si, "ORCA") {
  specs_.approximateSolutions = true;
  specs_.optimizingPaths = false;
  specs_.directed = true;
  specs_.multithreaded = false;
  // A value outside its range throws std::invalid_argument naming it, which OMPL's setParam
  // logs and reports as false (applyParameters then names the planner, key and range).
  for (const Range& r : kParameters) {
    params().declareParam<double>(
        r.name,
        [this, &r](double v) {
          r.check(v);
          settings_.*r.field = v;
        },
        [this, &r] { return settings_.*r.field; });
    params()[r.name].setRangeSuggestion(r.suggestion);
  }
}

ORCA::~ORCA() = default;

std::string ORCA::setParameter(const std::string& name, const std::string& value) {
  for (const Range& r : kParameters) {
    if (name != r.name) continue;
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (value.empty() || end != value.c_str() + value.size() || !std::isfinite(v)) {
      return name + ": '" + value + "' is not a finite number";
    }
    try {
      r.check(v);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    settings_.*r.field = v;
    return "";
  }
  return "no parameter '" + name + "'";
}

std::string ORCA::makeWorld() {
  const auto* rv = dynamic_cast<const ob::RealVectorStateSpace*>(si_->getStateSpace().get());
  if (rv == nullptr || rv->getDimension() != 2) return "plans in a 2D RealVectorStateSpace only";
  const auto* checker =
      dynamic_cast<const ompl_bridge::SceneValidityChecker*>(si_->getStateValidityChecker().get());
  if (checker == nullptr) {
    return "needs a POSH scene's validity checker (ompl_bridge::makeSpaceInformation): it reads "
           "the obstacles' shapes and velocities, which an app's checker does not give";
  }
  auto w = std::make_unique<World>();
  w->scene = &checker->dynamicScene();
  const scene::Scene& sc = w->scene->scene();
  const Vector2d lower(rv->getBounds().low[0], rv->getBounds().low[1]);
  const Vector2d upper(rv->getBounds().high[0], rv->getBounds().high[1]);
  w->step = std::make_unique<OrcaStep>(*w->scene, lower, upper);
  w->dt = sc.horizon.dt;
  w->max_speed = sc.robot.max_speed;
  world_ = std::move(w);
  return "";
}

void ORCA::setup() {
  ob::Planner::setup();
  world_.reset();
  setup_error_ = makeWorld();
  if (!setup_error_.empty()) {
    OMPL_ERROR("%s: %s", getName().c_str(), setup_error_.c_str());
    setup_ = false;
  }
  velocity_.setZero();
  velocity_time_ = -1.0;
}

void ORCA::clear() {
  ob::Planner::clear();
  velocity_.setZero();
  velocity_time_ = -1.0;
  last_feasible_ = false;
  if (world_) {
    world_->has_step = false;
    world_->sampled_goal_of = nullptr;
  }
}

ob::PlannerStatus ORCA::solve(const ob::PlannerTerminationCondition& ptc) {
  checkValidity();
  if (!world_) {
    OMPL_ERROR("%s: setup failed: %s", getName().c_str(), setup_error_.c_str());
    return ob::PlannerStatus::ABORT;
  }
  if (ptc) return ob::PlannerStatus::TIMEOUT;
  World& w = *world_;
  if (pdef_->getStartStateCount() == 0) {
    OMPL_ERROR("%s: no start state", getName().c_str());
    return ob::PlannerStatus::INVALID_START;
  }
  // The latest start: an online app replaces it every step. A start in collision is where the
  // robot is; ORCA's overlap rule moves it out.
  const ob::State* start = pdef_->getStartState(pdef_->getStartStateCount() - 1);
  if (!si_->satisfiesBounds(start)) {
    OMPL_ERROR("%s: the start state is outside the bounds", getName().c_str());
    return ob::PlannerStatus::INVALID_START;
  }
  const ob::GoalPtr& goal = pdef_->getGoal();
  ob::ScopedState<> goal_state(si_);
  if (auto* gs = dynamic_cast<const ob::GoalState*>(goal.get())) {
    si_->copyState(goal_state.get(), gs->getState());
  } else if (auto* region = dynamic_cast<const ob::GoalSampleableRegion*>(goal.get());
             region != nullptr && (w.sampled_goal_of == goal.get() || region->canSample())) {
    // One sample per goal object: a goal drawn anew at every step would move the target.
    if (w.sampled_goal_of != goal.get()) {
      region->sampleGoal(goal_state.get());
      w.sampled_goal = ompl_bridge::toPosition(goal_state.get(), 2).head<2>();
      w.sampled_goal_of = goal.get();
    }
    ompl_bridge::fromPosition(Vector3d(w.sampled_goal.x(), w.sampled_goal.y(), 0.0), 2,
                              goal_state.get());
  } else {
    OMPL_ERROR("%s: the goal must be a GoalState or a sampleable goal region", getName().c_str());
    return ob::PlannerStatus::UNRECOGNIZED_GOAL_TYPE;
  }
  const double now = w.scene->time();
  const Vector2d p = ompl_bridge::toPosition(start, 2).head<2>();
  const Vector2d g = ompl_bridge::toPosition(goal_state.get(), 2).head<2>();
  if (!si_->satisfiesBounds(goal_state.get())) {
    OMPL_ERROR("%s: the goal state is outside the bounds", getName().c_str());
    return ob::PlannerStatus::INVALID_GOAL;
  }
  // A goal under a static obstacle stays unreachable; one under a moving obstacle may clear.
  if (w.step->staticObstacleCovers(g)) {
    OMPL_ERROR("%s: the goal state is inside a static obstacle", getName().c_str());
    return ob::PlannerStatus::INVALID_GOAL;
  }

  // The velocity the robot moves at now: the one chosen at the previous step of this problem.
  const Vector2d own = velocity_time_ >= 0.0 && now >= velocity_time_ ? velocity_ : Vector2d(0, 0);
  // Preferred: straight at the goal, at full speed, arriving within one step when near.
  const Vector2d to_goal = g - p;
  const double goal_distance = to_goal.norm();
  const Vector2d preferred = goal_distance > 0.0
                                 ? Vector2d(to_goal / std::max(goal_distance / w.max_speed, w.dt))
                                 : Vector2d(0, 0);

  const solver::VelocityChoice choice = w.step->choose(p, own, preferred, settings_);
  velocity_ = choice.velocity;
  velocity_time_ = now;
  last_feasible_ = choice.feasible;

  // One step along it, inside the bounds.
  Vector2d next = p + velocity_ * w.dt;
  const auto& bounds = si_->getStateSpace()->as<ob::RealVectorStateSpace>()->getBounds();
  for (int a = 0; a < 2; ++a) next[a] = std::clamp(next[a], bounds.low[a], bounds.high[a]);
  w.from = p;
  w.to = next;
  w.has_step = true;
  auto path = std::make_shared<og::PathGeometric>(si_);
  path->append(start);
  ob::ScopedState<> next_state(si_);
  ompl_bridge::fromPosition(Vector3d(next.x(), next.y(), 0.0), 2, next_state.get());
  path->append(next_state.get());
  double distance_to_goal = 0.0;
  const bool exact = goal->isSatisfied(next_state.get(), &distance_to_goal);
  pdef_->addSolutionPath(path, !exact, exact ? 0.0 : distance_to_goal, getName());
  return exact ? ob::PlannerStatus::EXACT_SOLUTION : ob::PlannerStatus::APPROXIMATE_SOLUTION;
}

void ORCA::getPlannerData(ob::PlannerData& data) const {
  ob::Planner::getPlannerData(data);
  if (!world_ || !world_->has_step) return;
  ob::ScopedState<> from(si_), to(si_);
  ompl_bridge::fromPosition(Vector3d(world_->from.x(), world_->from.y(), 0.0), 2, from.get());
  ompl_bridge::fromPosition(Vector3d(world_->to.x(), world_->to.y(), 0.0), 2, to.get());
  data.addStartVertex(ob::PlannerDataVertex(from.get()));
  data.addEdge(ob::PlannerDataVertex(from.get()), ob::PlannerDataVertex(to.get()));
  data.decoupleFromPlanner();  // PlannerData keeps state pointers: let it own copies
  data.properties["feasible BOOLEAN"] = last_feasible_ ? "1" : "0";
}

}  // namespace posh::planners
