#include "posh/planners/GraphPlanner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <ompl/base/PlannerData.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/util/Exception.h>

#include "posh/graph/CostToGo.h"
#include "posh/graph/PlannerParameters.h"
#include "posh/graph/SpaceTimeSeeder.h"
#include "posh/ompl_bridge/CheckerDistance.h"
#include "posh/ompl_bridge/OmplScene.h"
#include "posh/ompl_bridge/TimedValidity.h"
#include "posh/planners/PlannerRegistry.h"
#include "posh/scene/SceneDistance.h"
#include "posh/scene/SpaceTimeHints.h"
#include "posh/util/Limits.h"

namespace posh::planners {

namespace ob = ompl::base;
namespace og = ompl::geometric;
using Eigen::VectorXd;

namespace {
// A solve before any commitStep (a one-shot query, or an online loop's first) plans the whole
// route up to this many windows' reach: a one-shot caller wants a path to the goal, and a
// route this short is cheap enough to plan whole once.
constexpr double kWholeRouteWindows = 4.0;
}  // namespace

const char* toString(Prediction p) {
  switch (p) {
    case Prediction::None:
      return "none";
    case Prediction::ConstantVelocity:
      return "constant_velocity";
    case Prediction::Oracle:
      return "oracle";
  }
  return "none";
}

Prediction parsePrediction(const std::string& name) {
  for (const Prediction p : {Prediction::None, Prediction::ConstantVelocity, Prediction::Oracle}) {
    if (name == toString(p)) return p;
  }
  throw std::invalid_argument("prediction must be none, constant_velocity or oracle, not '" + name +
                              "'");
}

struct GraphPlanner::Context {
  // The validity checker setup() read. Held so that what `scene` and `distance` point into
  // (the checker and the DynamicScene it shares) lives as long as this context, even if the
  // app gives the space information another checker before calling setup() again.
  ob::StateValidityCheckerPtr checker;
  const scene::DynamicScene* scene = nullptr;  // owned by `checker`; null for others' checkers
  // The app's own moving world (owned by `checker`), or null.
  const ompl_bridge::TimedValidityChecker* timed = nullptr;
  Prediction prediction = Prediction::None;  // what `distance` was made for (our scene only)
  double prediction_window = 0.0;            // [s], the same
  std::unique_ptr<distance::DistanceSource> distance;
  const char* source_kind = "scene";
  double grid_cell = 0.0;       // [m], for an isValid-only checker's field; 0 for other checkers
  bool distance_fresh = false;  // `distance` made since the last graph build
  graph::PlanningWorld world;
  // What the planner's space-time search knows of the world besides the distances: the box,
  // the robot, and for our scene which obstacles never move and how fast the others can.
  graph::SpaceTimeProblem space_time;
  // The receding horizon's cost-to-go on the static world, for the goal it was made for.
  std::unique_ptr<graph::CostToGo> cost_to_go;
  VectorXd cost_to_go_goal;
};

GraphPlanner::GraphPlanner(const ob::SpaceInformationPtr& si, const std::string& kind_name)
    : ob::Planner(si, kind_name),
      kind_(graph::graphPlannerKind(kind_name)),
      params_(graph::defaultPlannerSettings(kind_)) {
  specs_.approximateSolutions = true;
  specs_.optimizingPaths = false;
  specs_.directed = true;
  specs_.multithreaded = false;
  declareParameters();
  addPlannerProgressProperty("iterations INTEGER",
                             [this] { return std::to_string(total_iterations_.load()); });
  // The cost of the reported path in the problem's objective (as OMPL's planners report it),
  // not the graph's internal factor cost.
  addPlannerProgressProperty("best cost REAL",
                             [this] { return std::to_string(last_cost_.load()); });
}

GraphPlanner::~GraphPlanner() {
  if (goal_state_) si_->freeState(goal_state_);
}

void GraphPlanner::declareParameters() {
  for (const auto& spec : graph::plannerParameters()) {
    if (!spec.appliesTo(kind_)) continue;
    const std::string name = spec.name();
    // Declared as text so that the table parses the value: OMPL's own conversion would turn
    // "2.7" or "4abc" into 4 or 2 before a setter could see it. A rejected value throws
    // std::invalid_argument, which OMPL logs (with the reason) and turns into setParam = false;
    // setParameter() returns the reason to callers that want it.
    params().declareParam<std::string>(
        name,
        [this, name](const std::string& value) {
          const std::string error = setParameter(name, value);
          if (!error.empty()) throw std::invalid_argument(error);
        },
        [this, name] { return getParameter(name); });
    const std::string range = spec.omplRange();
    if (!range.empty()) params()[name].setRangeSuggestion(range);
  }
}

// ---- parameters -----------------------------------------------------------------------------

const graph::ParameterSpec* GraphPlanner::parameterSpec(const std::string& name) const {
  const graph::ParameterSpec* spec = graph::findPlannerParameter(name);
  return spec != nullptr && spec->appliesTo(kind_) ? spec : nullptr;
}

std::string GraphPlanner::setParameter(const std::string& name, const std::string& value) {
  const graph::ParameterSpec* spec = parameterSpec(name);
  if (spec == nullptr) {
    std::string names;
    for (const auto& p : graph::plannerParameters()) {
      if (parameterSpec(p.name())) names += (names.empty() ? "" : ", ") + p.name();
    }
    return getName() + " has no parameter '" + name + "'; its parameters: " + names;
  }
  if (name == "seed_planner") {
    const std::string error = checkSeedPlanner(value);
    if (!error.empty()) return error;
  }
  return spec->set(params_, value);
}

std::string GraphPlanner::getParameter(const std::string& name) const {
  const graph::ParameterSpec* spec = parameterSpec(name);
  return spec ? spec->get(params_) : std::string();
}

std::string GraphPlanner::checkSeedPlanner(const std::string& name) {
  if (name.empty() || name == "sampler") return "";
  const auto names = plannerNames();
  const auto& kinds = graph::graphPlannerKinds();
  const bool graph_planner =
      std::any_of(kinds.begin(), kinds.end(), [&](const auto& kind) { return name == kind.name; });
  if (std::find(names.begin(), names.end(), name) == names.end() || graph_planner) {
    return "seed_planner: '" + name +
           "' rejected; seed_planner must be empty, 'sampler' or an OMPL planner name "
           "(RRTConnect, RRTstar, ...)";
  }
  return "";
}

// ---- OMPL protocol --------------------------------------------------------------------------

void GraphPlanner::setup() {
  ob::Planner::setup();
  context_.reset();
  graph_.reset();  // a graph made for another world or another space must not be stepped
  auto ctx = std::make_unique<Context>();
  setup_error_ = makeContext(*ctx);
  if (!setup_error_.empty()) {
    OMPL_ERROR("%s: %s", getName().c_str(), setup_error_.c_str());
    setup_ = false;
    return;
  }
  if (!ctx->scene) {
    OMPL_INFORM("%s: planning on %s distances from the app's validity checker", getName().c_str(),
                ctx->source_kind);
  }
  context_ = std::move(ctx);
}

std::string GraphPlanner::makeContext(Context& ctx) const {
  auto space = si_->getStateSpace();
  const auto* rv = dynamic_cast<const ob::RealVectorStateSpace*>(space.get());
  if (rv == nullptr || (rv->getDimension() != 2 && rv->getDimension() != 3)) {
    return "needs a RealVectorStateSpace of dimension 2 or 3";
  }
  const auto& base_checker = si_->getStateValidityChecker();
  if (!base_checker) return "the space information has no state validity checker";
  graph::PlanningWorld& w = ctx.world;
  w.dimension = static_cast<int>(rv->getDimension());
  for (int k = 0; k < w.dimension; ++k) {
    w.lower[k] = rv->getBounds().low[k];
    w.upper[k] = rv->getBounds().high[k];
  }
  ctx.checker = base_checker;
  ctx.space_time.dimension = w.dimension;
  ctx.space_time.lower = w.lower;
  ctx.space_time.upper = w.upper;
  if (const auto* checker =
          dynamic_cast<const ompl_bridge::SceneValidityChecker*>(base_checker.get())) {
    // Our scene: exact FCL distances and gradients, obstacles at the scene's time.
    ctx.scene = &checker->dynamicScene();
    const scene::Scene& sc = checker->dynamicScene().scene();
    // One more row for the occupancy map (SceneDistance reports it as its own obstacle).
    w.obstacles = std::max<int>(1, static_cast<int>(sc.obstacles.size()) + (sc.map ? 1 : 0));
    w.horizon_duration = sc.horizon.duration;
    w.horizon_layers = sc.horizon.layers();
    w.robot_radius = sc.robot.radius;
    w.robot_max_speed = sc.robot.max_speed;
    w.knows_time = true;
    {
      scene::MotionHints hints = scene::motionHints(sc);
      ctx.space_time.static_obstacles = std::move(hints.static_obstacles);
      ctx.space_time.max_obstacle_speed = hints.max_obstacle_speed;
      ctx.space_time.appear_times = std::move(hints.appear_times);
      ctx.space_time.vanish_times = std::move(hints.vanish_times);
    }
    makeDistance(ctx);
    return "";
  }
  // Someone else's checker: its clearance or validity already includes the robot's extent. A
  // TimedValidityChecker answers at any time of the app's clock; any other only for now.
  w.robot_radius = 0.0;
  w.obstacles = 1;
  ctx.timed = dynamic_cast<const ompl_bridge::TimedValidityChecker*>(base_checker.get());
  w.knows_time = ctx.timed != nullptr;
  if (base_checker->getSpecs().clearanceComputationType != ob::StateValidityCheckerSpecs::NONE) {
    ctx.source_kind = ctx.timed ? "timed clearance" : "clearance";
    makeDistance(ctx);
    return "";
  }
  double cell = params_.sdf_resolution;
  if (cell <= 0) {
    const auto& b = rv->getBounds();
    double extent = 0;
    for (unsigned k = 0; k < rv->getDimension(); ++k)
      extent = std::max(extent, b.high[k] - b.low[k]);
    cell = extent / (rv->getDimension() == 2 ? 256.0 : 64.0);
  }
  // An explicit resolution too fine for the bounds is the caller's mistake: say so rather
  // than sample millions of states (or coarsen the field behind their back).
  const double cells = ompl_bridge::GridDistanceField::cellCount(si_, cell);
  if (!(cells <= static_cast<double>(util::kMaxDistanceFieldCells))) {
    const auto& b = rv->getBounds();
    double volume = 1;
    for (unsigned k = 0; k < rv->getDimension(); ++k) volume *= b.high[k] - b.low[k];
    const double finest = std::pow(volume / static_cast<double>(util::kMaxDistanceFieldCells),
                                   1.0 / static_cast<double>(rv->getDimension()));
    char text[320];
    std::snprintf(text, sizeof text,
                  "sdf_resolution = %g m gives a distance field of %.3g cells over these bounds, "
                  "more than the %zu allowed; use sdf_resolution >= %.3g m, or 0 for the "
                  "automatic cell",
                  cell, cells, util::kMaxDistanceFieldCells, 1.01 * finest);
    return text;
  }
  ctx.source_kind = ctx.timed ? "timed grid" : "grid";
  ctx.grid_cell = cell;
  try {
    makeDistance(ctx);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

void GraphPlanner::makeDistance(Context& ctx) const {
  ctx.prediction = prediction();
  ctx.prediction_window = params_.prediction_window;
  if (ctx.scene) {
    // constant_velocity: predicted poses from the scene's current time; none and oracle: the
    // true poses (none queries them at the current time only, see resolveGraphSettings).
    scene::SceneDistanceOptions options;
    if (prediction() == Prediction::ConstantVelocity) {
      options.poses = scene::SceneDistanceOptions::Poses::Predicted;
      options.history_window = params_.prediction_window;  // [s]; 0 = the velocity now
    }
    ctx.distance = std::make_unique<scene::SceneDistance>(*ctx.scene, options);
  } else if (ctx.grid_cell > 0) {
    // An isValid-only checker, sampled now: a field made at setup() would keep the app's world
    // as it was then. A timed checker's fields every dt of the graph, when a query needs them.
    if (ctx.timed) {
      const double dt = graph::resolveGraphSettings(params_, ctx.world).dt;
      ctx.distance =
          std::make_unique<ompl_bridge::TimedGridField>(si_, ctx.timed, ctx.grid_cell, dt);
    } else {
      ctx.distance = std::make_unique<ompl_bridge::GridDistanceField>(si_, ctx.grid_cell);
    }
  } else {
    // A checker with clearance: read at the query's time when it is a timed one.
    ctx.distance = std::make_unique<ompl_bridge::ClearanceDistance>(si_, ctx.timed);
  }
  ctx.distance_fresh = true;
}

void GraphPlanner::resampleWorld() {
  // A field sampled from isValid is the app's world when it was sampled; the graph keeps its
  // pointer to the source, so the source is refreshed in place.
  if (auto* timed = dynamic_cast<ompl_bridge::TimedGridField*>(context_->distance.get())) {
    timed->forget();
  } else if (auto* grid = dynamic_cast<ompl_bridge::GridDistanceField*>(context_->distance.get())) {
    *grid = ompl_bridge::GridDistanceField(si_, context_->grid_cell);
  }
}

void GraphPlanner::setProblemDefinition(const ob::ProblemDefinitionPtr& pdef) {
  ob::Planner::setProblemDefinition(pdef);
  problem_changed_ = true;
  sampled_goal_of_ = nullptr;
}

void GraphPlanner::clear() {
  ob::Planner::clear();
  graph_.reset();
  class_keeper_.reset();
  last_states_.clear();
  last_times_.clear();
  last_feasible_ = false;
  last_check_ = {};
  last_cost_ = std::numeric_limits<double>::infinity();
  stepped_ = false;
  windowed_ = false;
  window_owed_ = false;  // (online_ stays: how the app uses the planner, not the plan's data)
  had_best_path_ = false;
  sampled_goal_of_ = nullptr;
  total_iterations_ = 0;
  last_summary_ = {};
}

const distance::DistanceSource* GraphPlanner::distanceSource() const {
  return context_ ? context_->distance.get() : nullptr;
}

double GraphPlanner::worldTime() const {
  if (!context_) return 0.0;
  if (context_->scene) return context_->scene->time();
  return context_->timed ? context_->timed->now() : 0.0;
}

bool GraphPlanner::readStartAndGoal(VectorXd& start, VectorXd& goal, ob::PlannerStatus& status,
                                    bool stepped) {
  const int d = context_->world.dimension;
  // The most recent start on the ProblemDefinition: an online app replaces it every step, so
  // PlannerInputStates' "already seen" bookkeeping is not used.
  if (pdef_->getStartStateCount() == 0) {
    OMPL_ERROR("%s: no start state", getName().c_str());
    status = ob::PlannerStatus::INVALID_START;
    return false;
  }
  const ob::State* s = pdef_->getStartState(pdef_->getStartStateCount() - 1);
  if (!si_->satisfiesBounds(s) || !si_->isValid(s)) {
    if (!stepped) {
      OMPL_ERROR("%s: the start state is invalid (in collision or outside the bounds)",
                 getName().c_str());
      status = ob::PlannerStatus::INVALID_START;
      return false;
    }
    // Mid-execution the robot is where it is, even if an obstacle hit it: keep planning from
    // there so it can get out, rather than refusing.
    OMPL_DEBUG("%s: replanning from an invalid start", getName().c_str());
  }
  start = ompl_bridge::toPosition(s, d).head(d);
  start_state_ = s;
  const ob::GoalPtr& g = pdef_->getGoal();
  if (!g) {
    status = ob::PlannerStatus::INVALID_GOAL;
    return false;
  }
  if (!goal_state_) goal_state_ = si_->allocState();
  bool have = false;
  if (auto* gs = dynamic_cast<ob::GoalState*>(g.get())) {
    si_->copyState(goal_state_, gs->getState());
    sampled_goal_of_ = nullptr;
    have = true;
  } else if (auto* region = dynamic_cast<ob::GoalSampleableRegion*>(g.get())) {
    // Once per problem and goal object: a goal drawn anew at every call would move the graph's
    // goal at every online step.
    if (sampled_goal_of_ == g.get()) {
      have = true;
    } else if (region->canSample()) {
      region->sampleGoal(goal_state_);
      sampled_goal_of_ = g.get();
      have = true;
    }
  }
  if (!have) {
    OMPL_ERROR("%s: the goal must be a GoalState or a sampleable goal region", getName().c_str());
    status = ob::PlannerStatus::UNRECOGNIZED_GOAL_TYPE;
    return false;
  }
  const bool in_bounds = si_->satisfiesBounds(goal_state_);
  const bool valid = in_bounds && si_->isValid(goal_state_);
  goal = ompl_bridge::toPosition(goal_state_, d).head(d);
  if (!valid) {
    // Mid-episode a moving obstacle may pass over the goal: keep heading there. So may one that
    // is over it at the first solve, in our scene, which knows the obstacles' kinds: it may be
    // gone when the robot arrives (a person on the goal of a 500 m route).
    if (in_bounds && (stepped || goalCoveredOnlyByMovingObstacles(goal))) return true;
    OMPL_ERROR("%s: the goal state is invalid (in collision or outside the bounds)",
               getName().c_str());
    status = ob::PlannerStatus::INVALID_GOAL;
    return false;
  }
  return true;
}

bool GraphPlanner::goalCoveredOnlyByMovingObstacles(const VectorXd& goal) const {
  const Context& ctx = *context_;
  // An app's checker knows no kinds of obstacles: its invalid goal stays invalid.
  if (!ctx.scene || ctx.space_time.static_obstacles.empty()) return false;
  Eigen::Vector3d q = Eigen::Vector3d::Zero();
  q.head(goal.size()) = goal;
  std::vector<distance::ObstacleDistance> near;
  return graph::clearOfStaticObstacles(*ctx.distance, q, ctx.world.robot_radius, worldTime(),
                                       ctx.space_time.static_obstacles, near);
}

ob::PlannerStatus GraphPlanner::solve(const ob::PlannerTerminationCondition& ptc) {
  checkValidity();
  if (!context_) {
    OMPL_ERROR("%s: setup failed: %s", getName().c_str(),
               setup_error_.empty() ? "no context" : setup_error_.c_str());
    return ob::PlannerStatus::ABORT;
  }
  VectorXd start, goal;
  ob::PlannerStatus status;
  // A stepped graph accepts an invalid start (the robot is where it is); whether it is kept is
  // decided once the start and goal are read.
  // A receding-horizon window is rebuilt ahead once half of it is behind the robot.
  // A whole-route graph that only a one-shot solve was owed is replaced by a window once the
  // planner is stepped online.
  const bool window_spent =
      graph_ && graph_->built() &&
      ((windowed_ && graph_->rootLayer() >= window_rebuild_layer_) || (window_owed_ && online_));
  // A graph whose search found no way (its arrival is the deadline's, not a decision) searches
  // again at the next step: the prediction changes, and a way may open (design.md §4.1). A
  // window keeps its own rebuild rule.
  const bool search_again =
      graph_ && graph_->built() && no_way_ && !windowed_ && graph_->rootLayer() >= 1;
  const bool may_keep = graph_ && graph_->built() && !graph_->atGoal() && !problem_changed_ &&
                        !window_spent && !search_again;
  if (!readStartAndGoal(start, goal, status, may_keep && stepped_)) return status;
  // Polled from here on before every step that can take long (seeding, factor construction,
  // pattern, linearisation, analysis, each LM iteration, the refinement).
  if (ptc) return ob::PlannerStatus::TIMEOUT;
  // The graph is kept only for the problem, start and goal it holds: anything else changed
  // builds afresh (commitStep() is how an online loop moves the root).
  const bool keep = may_keep && start == root_position_ && goal == built_goal_;
  if (!keep) {
    if (!buildGraph(start, goal, ptc, status)) return status;
  } else {
    resampleWorld();
  }
  return optimizeAndReport(ptc, goal, keep && stepped_);
}

bool GraphPlanner::buildGraph(const VectorXd& start, const VectorXd& goal,
                              const ob::PlannerTerminationCondition& ptc,
                              ob::PlannerStatus& status) {
  graph_.reset();
  stepped_ = false;
  had_best_path_ = false;
  no_way_ = false;
  // `prediction` changed after setup(), or an isValid-only checker's world may have moved since
  // the last build: the distance source follows before the graph uses it.
  const bool stale_prediction = context_->prediction != prediction() ||
                                context_->prediction_window != params_.prediction_window;
  if ((context_->scene && stale_prediction) ||
      (context_->grid_cell > 0 && !context_->distance_fresh)) {
    makeDistance(*context_);
  }
  context_->distance_fresh = false;  // a sampled field is sampled again for the next build
  graph::TrajectoryGraphSettings s = graph::resolveGraphSettings(params_, context_->world);
  const int d = context_->world.dimension;
  graph::SeedPlan space_time;
  if (ptc) {
    status = ob::PlannerStatus::TIMEOUT;
    return false;
  }
  const bool fixed_arrival = params_.arrival == 0;
  const bool search_seeds =
      params_.space_time_seeds && kind_.has(graph::kSeveralChains) && params_.seed_planner.empty();
  // Receding horizon: a goal further than the window reaches is replaced by the window's end
  // on the static cost-to-go, passed at the speed the window plans for.
  VectorXd target = goal, target_velocity;
  windowed_ = false;
  window_owed_ = false;
  window_rebuild_layer_ = 0;
  const double window_speed = windowSpeed(s);
  const double reach = window_speed * params_.window;
  // The field is made only for a goal the window cannot reach in a straight line (the path
  // along the field is never shorter): short problems never pay for it. Until the planner is
  // stepped online (commitStep) a solve is taken for a one-shot query, which wants the whole
  // route, unless that is more than kWholeRouteWindows windows long.
  const double straight = (goal - start).norm();
  bool use_window = !fixed_arrival && params_.window > 0 && s.max_speed > 0 && straight > reach;
  if (use_window && !online_ && straight <= kWholeRouteWindows * reach) {
    use_window = false;
    window_owed_ = true;
  }
  if (use_window) {
    if (const graph::CostToGo* field = costToGo(goal)) {
      Eigen::Vector3d from = Eigen::Vector3d::Zero();
      from.head(d) = start;
      if (field->cost(from) > reach + 2.0 * field->cell()) {
        windowEnd(*field, from, reach, window_speed, target, target_velocity);
        windowed_ = true;
      }
    }
  }
  if (windowed_) {
    s.support_states = std::min(
        s.support_states, std::max(graph::kMinArrivalLayers,
                                   static_cast<int>(std::ceil(params_.window / s.dt - 1e-9))));
  }
  if (!fixed_arrival || search_seeds) {
    space_time = searchSpaceTime(s, start, target, search_seeds, windowed_);
    if (space_time.feasible && !fixed_arrival) s.support_states = space_time.layers;
    // No way under the prediction: the graph still arrives by the deadline, not after it (a
    // whole horizon's layers from a late build crept back to the goal too slowly to make it).
    if (!space_time.feasible && !fixed_arrival) s.support_states = deadlineLayers(s);
    // Searched again at the next step (solve()); only where the deadline shrinks the next
    // graph: rebuilt with the same N every step, an app's robot never got closer.
    no_way_ = !space_time.feasible && !fixed_arrival && deadlineKnown();
    if (space_time.feasible && windowed_) target = space_time.end;  // clear of moving obstacles
  }
  if (windowed_) window_rebuild_layer_ = std::max(1, s.support_states / 2);
  growing_ = windowed_ && params_.window_growth;
  // A grown graph keeps its pruned nodes' slots: rebuilt after two windows of steps, so that
  // loops over the graph's nodes do not grow with the route.
  if (growing_) window_rebuild_layer_ = 2 * s.support_states;
  try {
    graph_ = std::make_unique<graph::TrajectoryGraph>(s, d, context_->distance.get());
  } catch (const std::invalid_argument& e) {
    OMPL_ERROR("%s: %s", getName().c_str(), e.what());
    status = ob::PlannerStatus::ABORT;
    return false;
  }
  VectorXd start_state = VectorXd::Zero(2 * d);
  start_state.head(d) = start;
  const bool timed_seeds = !space_time.seeds.empty();
  const auto seeds = timed_seeds ? space_time.seeds : seedChains(start, target, s.chains, ptc);
  const std::function<bool()> stop = [&ptc] { return static_cast<bool>(ptc); };
  if (ptc ||
      !graph_->build(start_state, target, worldTime(), seeds.empty() ? nullptr : &seeds, stop,
                     timed_seeds ? graph::SeedTiming::PerLayer : graph::SeedTiming::ArcLength,
                     target_velocity)) {
    graph_.reset();  // the next solve() builds afresh
    status = ob::PlannerStatus::TIMEOUT;
    return false;
  }
  root_position_ = start;
  built_goal_ = goal;
  problem_changed_ = false;
  class_keeper_.reset();
  // Class keeping grows chains along the search's ways (design.md §4.3).
  if (params_.search_regrowth && params_.graph.keep_classes && kind_.has(graph::kKeptGraph)) {
    class_keeper_.setWayFinder(
        [this](const std::vector<std::vector<VectorXd>>& guides,
               std::vector<std::vector<VectorXd>>& ways) { return findWays(guides, ways); });
  } else {
    class_keeper_.setWayFinder({});
  }
  afterCommit(*graph_, class_keeper_, false);
  return true;
}

bool GraphPlanner::deadlineKnown() const {
  // Our scene's horizon is the episode's deadline, unless the graph's duration is set.
  return context_->scene && params_.total_time <= 0 && params_.support_states <= 0;
}

int GraphPlanner::deadlineLayers(const graph::TrajectoryGraphSettings& s) const {
  // A graph built later gets what is left.
  if (!deadlineKnown()) return s.support_states;
  const double left = context_->world.horizon_duration - worldTime();
  // In the last steps the graph ends at the deadline (graph::kMinDeadlineLayers).
  return std::clamp(static_cast<int>(std::floor(left / s.dt + 1e-9)), graph::kMinDeadlineLayers,
                    s.support_states);
}

double GraphPlanner::windowSpeed(const graph::TrajectoryGraphSettings& s) const {
  return graph::kSpeedHingeFraction * s.max_speed / params_.arrival_slack;
}

void GraphPlanner::windowEnd(const graph::CostToGo& field, const Eigen::Vector3d& from,
                             double distance, double speed, VectorXd& end,
                             VectorXd& velocity) const {
  const int d = context_->world.dimension;
  const Eigen::Vector3d at = field.along(from, distance);
  const Eigen::Vector3d heading = field.along(from, distance + 2.0 * field.cell()) - at;
  end = at.head(d);
  velocity = heading.norm() > 0 ? VectorXd((speed / heading.norm()) * heading.head(d))
                                : VectorXd(VectorXd::Zero(d));
}

void GraphPlanner::growWindow() {
  graph::TrajectoryGraph& g = *graph_;
  if (g.atGoal()) return;
  const graph::TrajectoryGraphSettings& s = g.settings();
  const int d = context_->world.dimension;
  // Not past the scene's horizon (the episode's deadline).
  const double horizon = context_->world.horizon_duration;
  if (context_->scene && horizon > 0 &&
      worldTime() + (s.support_states + 1 - g.rootLayer()) * s.dt > horizon + 1e-9) {
    return;
  }
  const graph::CostToGo* field = costToGo(built_goal_);
  if (field == nullptr) return;
  const double speed = windowSpeed(s);
  const double step = speed * s.dt;
  Eigen::Vector3d from = Eigen::Vector3d::Zero();
  from.head(d) = g.state(g.topology().goal()).head(d);
  VectorXd end, velocity;
  if (field->cost(from) <= step + 2.0 * field->cell()) {
    // The goal is one step away: the window's end becomes it, at rest.
    end = built_goal_;
    velocity = VectorXd::Zero(d);
    windowed_ = false;
  } else {
    windowEnd(*field, from, step, speed, end, velocity);
  }
  try {
    g.extendGoal(end, velocity);
  } catch (const std::exception& e) {
    OMPL_WARN("%s: the window stops growing: %s", getName().c_str(), e.what());
    growing_ = false;
    window_rebuild_layer_ = std::max(1, g.rootLayer() + 1);
  }
}

const graph::CostToGo* GraphPlanner::costToGo(const VectorXd& goal) {
  Context& ctx = *context_;
  if (ctx.cost_to_go && ctx.cost_to_go_goal == goal) return ctx.cost_to_go.get();
  ctx.cost_to_go.reset();
  const graph::PlanningWorld& w = ctx.world;
  graph::CostToGoProblem p;
  p.dimension = w.dimension;
  p.lower = w.lower;
  p.upper = w.upper;
  p.goal.head(w.dimension) = goal;
  p.robot_radius = w.robot_radius;
  p.time = worldTime();
  // Our scene's static obstacles; an app's checker knows no kinds: its world now.
  p.static_obstacles = ctx.space_time.static_obstacles;
  try {
    ctx.cost_to_go = std::make_unique<graph::CostToGo>(*ctx.distance, p);
  } catch (const std::invalid_argument& e) {
    OMPL_WARN("%s: no receding horizon: %s", getName().c_str(), e.what());
    return nullptr;
  }
  ctx.cost_to_go_goal = goal;
  return ctx.cost_to_go.get();
}

graph::SeedRequest GraphPlanner::seedRequest(const graph::TrajectoryGraphSettings& s,
                                             const VectorXd& start, const VectorXd& goal,
                                             int max_layers, bool window) {
  graph::SpaceTimeProblem& world = context_->space_time;
  world.robot_radius = s.robot_radius;
  world.max_speed = s.max_speed;
  graph::SeedRequest request;
  request.start = start;
  request.goal = goal;
  request.time = worldTime();
  request.frozen = !s.time_aware;
  request.max_layers = max_layers;
  if (window) {
    // The window's part of the world: the box around start and window end, with room for
    // the chains' ellipses and detours.
    Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
    a.head(start.size()) = start;
    b.head(goal.size()) = goal;
    const double margin = 0.5 * (a - b).norm() + s.robot_radius + s.safety_distance;
    request.clip_box = true;
    request.lower = a.cwiseMin(b).array() - margin;
    request.upper = a.cwiseMax(b).array() + margin;
  }
  return request;
}

graph::SeedPlan GraphPlanner::searchSpaceTime(const graph::TrajectoryGraphSettings& s,
                                              const VectorXd& start, const VectorXd& goal,
                                              bool seeds, bool window) {
  graph::SeedRequest request = seedRequest(s, start, goal, s.support_states, window);
  request.seeds = seeds;
  if (params_.arrival != 0) {
    request.slack = params_.arrival_slack;
    request.max_layers = deadlineLayers(s);
  }
  // Anywhere within one planned step of the window end.
  if (window) request.goal_tolerance = graph::kSpeedHingeFraction * s.max_speed * s.dt;
  graph::SeedPlan plan =
      graph::SpaceTimeSeeder(*context_->distance, context_->space_time).plan(s, request);
  if (!plan.feasible) plan.layers = s.support_states;
  return plan;
}

bool GraphPlanner::findWays(const std::vector<std::vector<VectorXd>>& guides,
                            std::vector<std::vector<VectorXd>>& ways) {
  const graph::TrajectoryGraph& g = *graph_;
  const graph::TrajectoryGraphSettings& s = g.settings();
  const int layers = s.support_states - g.rootLayer();
  if (layers < 2 || guides.empty()) return false;
  graph::SeedRequest request =
      seedRequest(s, guides.front().front(), guides.front().back(), layers, windowed_);
  request.guides = &guides;
  request.margin_only = true;
  graph::SeedPlan plan =
      graph::SpaceTimeSeeder(*context_->distance, context_->space_time).plan(s, request);
  if (!plan.feasible || plan.seeds.size() != guides.size()) return false;
  ways = std::move(plan.seeds);
  return true;
}

bool GraphPlanner::rescueBestPath() {
  const graph::TrajectoryGraph& g = *graph_;
  const graph::GraphPath& best = g.best();
  const graph::TrajectoryGraphSettings& s = g.settings();
  const int layers = s.support_states - g.rootLayer();
  if (layers < 2 || static_cast<int>(best.nodes.size()) != layers + 1) return false;
  const int d = g.dimension();
  std::vector<std::vector<VectorXd>> guides(1);
  std::vector<VectorXd>& guide = guides[0];
  guide.reserve(best.nodes.size());
  for (int n : best.nodes) guide.push_back(g.state(n).head(d));
  // The graph's own ends: its root and goal nodes (a window end stays where it was built).
  std::vector<std::vector<VectorXd>> ways;
  if (!findWays(guides, ways) || ways[0].size() != guide.size()) return false;
  class_keeper_.rescue(*graph_, ways[0]);
  return true;
}

std::vector<std::vector<VectorXd>> GraphPlanner::seedChains(
    const VectorXd& start, const VectorXd& goal, int chains,
    const ob::PlannerTerminationCondition& ptc) {
  std::vector<std::vector<VectorXd>> seeds;
  if (params_.seed_planner.empty()) return seeds;
  const int d = context_->world.dimension;
  auto toState = [&](const VectorXd& p, ob::State* st) {
    Eigen::Vector3d q = Eigen::Vector3d::Zero();
    q.head(d) = p;
    ompl_bridge::fromPosition(q, d, st);
  };
  if (params_.seed_planner == "sampler") {
    // One valid via-point per chain: start -> via -> goal.
    auto sampler = si_->allocValidStateSampler();
    ob::State* via = si_->allocState();
    for (int c = 0; c < chains && !ptc; ++c) {
      if (!sampler->sample(via)) continue;
      seeds.push_back({start, ompl_bridge::toPosition(via, d).head(d), goal});
    }
    si_->freeState(via);
  } else {
    ob::ScopedState<> from(si_), to(si_);
    toState(start, from.get());
    toState(goal, to.get());
    for (int c = 0; c < chains && !ptc; ++c) {
      ob::PlannerPtr seeder = allocatePlanner(params_.seed_planner, si_);
      auto pdef = std::make_shared<ob::ProblemDefinition>(si_);
      pdef->setStartAndGoalStates(from, to);
      seeder->setProblemDefinition(pdef);
      seeder->setup();
      const auto status = seeder->solve(ob::PlannerTerminationCondition(
          [&ptc, t_end = std::chrono::steady_clock::now() +
                         std::chrono::duration<double>(params_.seed_time)] {
            return ptc() || std::chrono::steady_clock::now() > t_end;
          }));
      if (status != ob::PlannerStatus::EXACT_SOLUTION) continue;
      auto path = std::dynamic_pointer_cast<og::PathGeometric>(pdef->getSolutionPath());
      if (!path) continue;
      std::vector<VectorXd> poly;
      for (std::size_t i = 0; i < path->getStateCount(); ++i) {
        poly.push_back(ompl_bridge::toPosition(path->getState(i), d).head(d));
      }
      seeds.push_back(std::move(poly));
    }
  }
  if (seeds.empty()) {
    OMPL_WARN("%s: seeding with %s found no path; using ellipses", getName().c_str(),
              params_.seed_planner.c_str());
    return seeds;
  }
  // Adjacent chains must be spatial neighbours: order the seeds by the signed lateral offset of
  // their mean point from the start-goal axis.
  const VectorXd axis = (goal - start).normalized();
  VectorXd normal = VectorXd::Zero(d);
  normal[0] = -axis[1];
  normal[1] = axis[0];
  auto offset = [&](const std::vector<VectorXd>& poly) {
    VectorXd mean = VectorXd::Zero(d);
    for (const auto& p : poly) mean += p;
    return ((mean / static_cast<double>(poly.size())) - start).dot(normal);
  };
  std::stable_sort(seeds.begin(), seeds.end(),
                   [&](const auto& a, const auto& b) { return offset(a) < offset(b); });
  // Fewer seeds than chains: the remaining chains keep their ellipse initialisation.
  return seeds;
}

bool GraphPlanner::canCommitStep() const {
  return graph_ && graph_->built() && !graph_->atGoal() && graph_->best().nodes.size() >= 2;
}

void GraphPlanner::commitStep(const VectorXd& measured) {
  if (!canCommitStep()) {
    throw std::logic_error(getName() + "::commitStep: no best path to step along");
  }
  const int d = context_->world.dimension;
  VectorXd state;
  if (measured.size() == 2 * d) {
    state = measured;
  } else if (measured.size() == d) {
    // OMPL states carry positions only: keep the planned velocity of the node stepped to.
    state = graph_->state(graph_->best().nodes[1]);
    state.head(d) = measured;
  } else {
    throw std::invalid_argument(getName() + "::commitStep: the measured state has " +
                                std::to_string(measured.size()) + " entries, not " +
                                std::to_string(d) + " (position) or " + std::to_string(2 * d) +
                                " (position and velocity)");
  }
  graph_->commit(state, worldTime());
  root_position_ = state.head(d);
  stepped_ = true;
  online_ = true;
  if (windowed_ && growing_) growWindow();
  afterCommit(*graph_, class_keeper_, true);
}

void GraphPlanner::afterCommit(graph::TrajectoryGraph& graph, graph::ClassKeeper& keeper,
                               bool /*committed*/) {
  // GPMP2 has one chain and GPMPGraph keeps one path by design: they only count.
  keeper.update(graph, false);
}

ob::OptimizationObjectivePtr GraphPlanner::objective() const {
  if (pdef_ && pdef_->hasOptimizationObjective()) return pdef_->getOptimizationObjective();
  return std::make_shared<ob::PathLengthOptimizationObjective>(si_);
}

std::shared_ptr<og::PathGeometric> GraphPlanner::toOmplPath(
    const std::vector<VectorXd>& states) const {
  auto path = std::make_shared<og::PathGeometric>(si_);
  const int d = context_->world.dimension;
  ob::State* st = si_->allocState();
  for (const auto& x : states) {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    p.head(d) = x.head(d);
    ompl_bridge::fromPosition(p, d, st);
    si_->enforceBounds(st);
    path->append(st);
  }
  si_->freeState(st);
  // OMPL's planners start at the start state itself and end at the goal state itself; the
  // graph's root and goal are pinned by priors only up to their sigma (about 1e-5 m). A
  // receding horizon's graph ends at its window end, not at the goal.
  if (path->getStateCount() == 0 && start_state_) path->append(start_state_);
  if (start_state_) si_->copyState(path->getState(0), start_state_);
  if (goal_state_ && path->getStateCount() >= 2 && !windowed_) {
    si_->copyState(path->getState(path->getStateCount() - 1), goal_state_);
  }
  return path;
}

bool GraphPlanner::timedCheckAvailable() const {
  return context_->timed != nullptr ||
         dynamic_cast<const ompl_bridge::SceneMotionValidator*>(si_->getMotionValidator().get());
}

bool GraphPlanner::validPrefix(const og::PathGeometric& path, const std::vector<double>* times,
                               og::PathGeometric& prefix,
                               const ob::PlannerTerminationCondition* ptc,
                               std::size_t* failed_segment) const {
  prefix.clear();
  const std::size_t n = path.getStateCount();
  if (n == 0) return true;
  if (times && times->size() != n) times = nullptr;  // not this path's times: check at now
  const auto* scene_mv =
      dynamic_cast<const ompl_bridge::SceneMotionValidator*>(si_->getMotionValidator().get());
  const ompl_bridge::TimedValidityChecker* timed = times ? context_->timed : nullptr;
  const int d = context_->world.dimension;
  // The motion from a at ta to b at tb: with times at the robot's times (our validator's
  // continuous check or the app's timed checker), else as the space information checks it.
  auto motionOk = [&](const ob::State* a, double ta, const ob::State* b, double tb,
                      std::pair<ob::State*, double>* last_valid) {
    if (times && scene_mv) {
      const double f = scene_mv->validFractionAt(ompl_bridge::toPosition(a, d), ta,
                                                 ompl_bridge::toPosition(b, d), tb);
      if (f >= 1.0) return true;
      if (last_valid) {
        si_->getStateSpace()->interpolate(a, b, f, last_valid->first);
        last_valid->second = f;
      }
      return false;
    }
    if (timed) return ompl_bridge::checkTimedMotion(*si_, *timed, a, ta, b, tb, last_valid);
    return last_valid ? si_->checkMotion(a, b, *last_valid) : si_->checkMotion(a, b);
  };
  const ob::State* first = path.getState(0);
  if (failed_segment) *failed_segment = 0;
  const bool first_valid = timed ? timed->isValidAt(first, (*times)[0]) : si_->isValid(first);
  if (!si_->satisfiesBounds(first) || !first_valid) {
    prefix.append(first);
    return false;
  }
  std::size_t i = 0;  // path states 0..i are in bounds and joined by valid segments
  // With our own motion validator, its polyline check accepts the leading segments with far
  // fewer distance queries than one checkMotion per segment (it reuses each query across
  // segment ends); the first segment it does not accept goes through motionOk below.
  if (scene_mv) {
    std::vector<scene::Vec3> points(n);
    for (std::size_t k = 0; k < n; ++k) points[k] = ompl_bridge::toPosition(path.getState(k), d);
    std::function<bool()> stop;
    if (ptc) stop = [ptc] { return static_cast<bool>(*ptc); };
    const std::size_t certified =
        times ? scene_mv->validSegmentsAt(points, *times, stop)
              : scene_mv->validSegments(points, scene_mv->sceneTime(), stop);
    while (i < certified && si_->satisfiesBounds(path.getState(i + 1))) ++i;
    if (i + 1 == n) return true;  // all of it: no prefix to copy
  }
  for (std::size_t k = 0; k <= i; ++k) prefix.append(path.getState(k));
  std::pair<ob::State*, double> last_valid(si_->allocState(), 0.0);
  bool all = true;
  for (; i + 1 < n; ++i) {
    if (ptc && *ptc) {
      if (failed_segment) *failed_segment = i;
      all = false;
      break;
    }
    const ob::State* a = path.getState(i);
    const ob::State* b = path.getState(i + 1);
    const double ta = times ? (*times)[i] : 0.0;
    const double tb = times ? (*times)[i + 1] : 0.0;
    last_valid.second = 0.0;
    if (si_->satisfiesBounds(b) && motionOk(a, ta, b, tb, &last_valid)) {
      prefix.append(b);
      continue;
    }
    // The validator's last valid point of the failing segment, if it got anywhere; checked
    // again because a validator may only report an interpolation fraction.
    if (last_valid.second > 0.0 && si_->satisfiesBounds(last_valid.first) &&
        motionOk(a, ta, last_valid.first, ta + last_valid.second * (tb - ta), nullptr)) {
      prefix.append(last_valid.first);
    }
    if (failed_segment) *failed_segment = i;
    all = false;
    break;
  }
  si_->freeState(last_valid.first);
  return all;
}

std::shared_ptr<og::PathGeometric> GraphPlanner::refine(
    const graph::GraphPath& best, const VectorXd& goal,
    const ob::PlannerTerminationCondition& ptc) const {
  const int d = context_->world.dimension;
  const std::function<bool()> stop = [&ptc] { return static_cast<bool>(ptc); };
  std::vector<std::vector<VectorXd>> seeds(1);
  for (int node : best.nodes) seeds[0].push_back(graph_->state(node).head(d));
  const VectorXd start_state = graph_->state(graph_->topology().root());
  // The margin grows by a hundredth of the largest bound extent per round, or by two cells of
  // a sampled field (its zero level is only known to about a cell).
  const auto& bounds = si_->getStateSpace()->as<ob::RealVectorStateSpace>()->getBounds();
  double extent = 0;
  for (int k = 0; k < d; ++k) extent = std::max(extent, bounds.high[k] - bounds.low[k]);
  double margin_step = 0.01 * extent;
  if (const auto* grid =
          dynamic_cast<const ompl_bridge::GridDistanceField*>(context_->distance.get())) {
    margin_step = std::max(margin_step, 2.0 * grid->cellSize());
  }
  graph::TrajectoryGraphSettings s = graph_->settings();
  s.chains = 1;
  constexpr int kRounds = 3;
  for (int round = 1; round <= kRounds && !ptc; ++round) {
    s.check_inter = std::min(40, std::max(10, 2 * s.check_inter));
    s.safety_distance += margin_step;
    graph::TrajectoryGraph g(s, d, context_->distance.get());
    if (!g.build(start_state, goal, worldTime(), &seeds, stop)) return nullptr;
    g.optimize(stop);
    const graph::GraphPath* b_or_null = g.updateBestPath(stop);
    if (!b_or_null || b_or_null->nodes.empty()) return nullptr;
    const graph::GraphPath& b = *b_or_null;
    std::vector<double> times;
    auto path = toOmplPath(g.densePath(b, 2 * params_.path_density + 1, &times));
    // Checked as the plan it repairs was: at the robot's times when the plan is timed.
    const bool timed = s.time_aware && timedCheckAvailable();
    for (double& t : times) t += worldTime();
    og::PathGeometric prefix(si_);
    if (validPrefix(*path, timed ? &times : nullptr, prefix, &ptc) &&
        pdef_->getGoal()->isSatisfied(path->getStates().back())) {
      OMPL_DEBUG("%s: plan repaired in %d refinement round(s)", getName().c_str(), round);
      return path;
    }
    seeds[0].clear();
    for (int node : b.nodes) seeds[0].push_back(g.state(node).head(d));
  }
  return nullptr;
}

VectorXd GraphPlanner::plannedStateAt(double t) const {
  if (last_states_.empty() || last_times_.size() != last_states_.size()) {
    throw std::logic_error(getName() + "::plannedStateAt: no planned path yet");
  }
  std::size_t k = 0;
  while (k + 1 < last_times_.size() && last_times_[k] < t - 1e-9) ++k;
  return last_states_[k];
}

ob::PlannerStatus GraphPlanner::optimizeAndReport(const ob::PlannerTerminationCondition& ptc,
                                                  const VectorXd& goal, bool online) {
  last_check_ = {};
  graph_->setTime(worldTime());
  const std::function<bool()> stop = [&ptc] { return static_cast<bool>(ptc); };
  last_summary_ = graph_->optimize(stop);
  total_iterations_ += last_summary_.iterations;
  if (ptc && last_summary_.iterations == 0 && !online) {
    // Out of time before the first iteration: extracting and checking a path from the
    // initial values would cost milliseconds more (every edge evaluated) for an answer that is
    // at best approximate.
    return ob::PlannerStatus::TIMEOUT;
  }
  // Evaluating every edge costs distance queries (milliseconds on a large graph): outside an
  // online step it stops with the condition, and there is no answer then.
  const graph::GraphPath* best_or_null =
      graph_->updateBestPath(online ? std::function<bool()>() : stop);
  if (!best_or_null) return ob::PlannerStatus::TIMEOUT;
  // A best path that collides under the prediction while the prediction admits a way: that
  // way becomes a chain and this step's plan as the search found it. Optimising it again in the
  // same step lost it in 42 of 121 rescues on the tuning windows (the obstacle hinges trade
  // clearance against smoothness), and on families seeds 100-139 and those windows 182 of 208
  // episodes succeeded that way, 185 without; the next step's warm solve smooths it with the
  // rest.
  if (!best_or_null->feasible && params_.search_regrowth && params_.graph.keep_classes &&
      kind_.has(graph::kKeptGraph) && !ptc && rescueBestPath()) {
    best_or_null = graph_->updateBestPath(online ? std::function<bool()>() : stop);
    if (!best_or_null) return ob::PlannerStatus::TIMEOUT;
  }
  const graph::GraphPath& best = *best_or_null;
  if (best.nodes.empty()) return ob::PlannerStatus::ABORT;
  afterBestPath(*graph_, !had_best_path_);
  had_best_path_ = true;
  last_feasible_ = best.feasible;
  last_states_ = graph_->densePath(best, params_.path_density, &last_times_);
  const bool timed_out = last_summary_.termination == solver::TerminationReason::Terminated;
  if (!best.feasible && timed_out && last_summary_.iterations == 0) {
    return ob::PlannerStatus::TIMEOUT;
  }
  // Exactness is decided by the space information's own checks, not by the graph's sampled
  // distances: an app's checker, motion validator or resolution can disagree with them. A plan
  // whose factors read the world at their own times is checked at those times when the check
  // can take them (our motion validator, an app's timed checker); a frozen plan at now.
  std::shared_ptr<og::PathGeometric> path = toOmplPath(last_states_);
  auto prefix = std::make_shared<og::PathGeometric>(si_);
  const ob::GoalPtr& goal_region = pdef_->getGoal();
  const bool timed_plan = graph_->settings().time_aware;
  const bool timed_check = timed_plan && timedCheckAvailable();
  std::vector<double> times;
  if (timed_check) {
    for (double t : last_times_) times.push_back(worldTime() + t);
  }
  last_check_.at_plan_times = timed_check;
  // Our scene's oracle is the truth the check reads; constant velocity, and whatever an app's
  // checker says of its future, are predictions.
  last_check_.planned_against_prediction =
      timed_plan && !(context_->scene && prediction() == Prediction::Oracle);
  // Outside an online step the check stops when the condition fires (what is checked by then
  // is a valid prefix, so an approximate answer); a replan's check runs to the end, since it
  // is what tells the online loop whether the step's plan is collision-free.
  const ob::PlannerTerminationCondition* check_ptc = online ? nullptr : &ptc;
  std::size_t failed_segment = 0;
  const bool all_valid =
      validPrefix(*path, timed_check ? &times : nullptr, *prefix, check_ptc, &failed_segment);
  if (all_valid) prefix = path;  // a valid path that misses the goal is its own valid prefix
  bool exact = all_valid && goal_region->isSatisfied(path->getStates().back());
  // Repair only where the check sees the world the plan was made for: a frozen plan checked
  // frozen, a plan on the truth checked on the truth. A plan against predicted motion that
  // the check rejects disagrees with it on purpose; no margin repairs that.
  const bool check_sees_the_plans_world =
      timed_check ? !last_check_.planned_against_prediction : !timed_plan;
  last_check_.collision_free = all_valid;
  // (A window's plan ends short of the goal by design: nothing to repair.)
  if (!exact && !windowed_ && best.feasible && !online && !ptc && check_sees_the_plans_world) {
    // The graph thinks the plan is collision-free but the app's check says no: penetrations
    // between obstacle checks or a field's resolution. Repair while time is left. (Not mid
    // episode: a replan's budget is the step's, and the executed plan is the graph's.)
    if (auto repaired = refine(best, goal, ptc)) {
      path = repaired;
      exact = true;
      last_check_.collision_free = true;
    }
  }
  last_check_.passed = exact;
  if (!exact) {
    if (!all_valid && failed_segment < last_times_.size()) {
      last_check_.failed_at = last_times_[failed_segment];
    }
    last_check_.reason = !all_valid
                             ? (ptc && !online ? "the termination condition fired during the check"
                                               : "the space information rejects a segment")
                             : "the plan does not reach the goal region";
    if (!all_valid && last_check_.planned_against_prediction && best.feasible) {
      last_check_.reason +=
          timed_check
              ? " at the time the robot would be there: the obstacles' predicted motion "
                "(prediction=" +
                    getParameter("prediction") + ") differs from the checker's"
              : ", checked at the current time: the plan was made against predicted motion "
                "(prediction=" +
                    getParameter("prediction") + ") and crosses where obstacles are now on purpose";
    }
    // One-shot plans explain themselves; a step of an episode would say it every step.
    if (!online && last_check_.planned_against_prediction && !all_valid) {
      OMPL_WARN(
          "%s: APPROXIMATE: %s (t = %.3g s after now). Against a world that does not "
          "move, use prediction=none; against moving obstacles, check the plan at its "
          "times (posh::ompl_bridge::TimedValidityChecker, SceneMotionValidator)",
          getName().c_str(), last_check_.reason.c_str(), last_check_.failed_at);
    } else if (!online && all_valid && windowed_) {
      // Valid but short of the goal: the receding horizon ends the plan at the window's end.
      OMPL_WARN(
          "%s: APPROXIMATE: %s: it ends at the receding horizon's window end (window = "
          "%s s; window=0 plans to the goal)",
          getName().c_str(), last_check_.reason.c_str(), getParameter("window").c_str());
    }
  }
  const ob::OptimizationObjectivePtr obj = objective();
  ob::PlannerSolution solution(exact ? path : prefix);
  solution.setPlannerName(getName());
  if (!exact) {
    // OMPL's meaning: a valid path that stops short, the difference its distance to the goal.
    double difference = std::numeric_limits<double>::infinity();
    goal_region->isSatisfied(prefix->getStates().back(), &difference);
    solution.setApproximate(difference);
  }
  og::PathGeometric& reported = exact ? *path : *prefix;
  const double cost = reported.cost(obj).value();
  last_cost_ = cost;
  const auto& callback = pdef_->getIntermediateSolutionCallback();
  if (callback) {
    std::vector<const ob::State*> states(reported.getStates().begin(), reported.getStates().end());
    callback(this, states, ob::Cost(cost));
  }
  pdef_->addSolutionPath(solution);
  return exact ? ob::PlannerStatus::EXACT_SOLUTION : ob::PlannerStatus::APPROXIMATE_SOLUTION;
}

void GraphPlanner::getPlannerData(ob::PlannerData& data) const {
  ob::Planner::getPlannerData(data);
  if (!graph_ || !graph_->built()) return;
  const auto& topo = graph_->topology();
  const int d = context_ ? context_->world.dimension : 2;
  // Tags: 0 for the root (start), chain index + 1 for chain nodes, chains + 1 for the goal.
  auto tag = [&topo](int n) {
    if (n == topo.root()) return 0;
    if (n == topo.goal()) return topo.chains() + 1;
    return topo.node(n).chain + 1;
  };
  const ob::OptimizationObjectivePtr obj = objective();
  std::vector<ob::State*> states(topo.nodes().size(), nullptr);
  for (std::size_t n = 0; n < topo.nodes().size(); ++n) {
    const auto& node = topo.node(n);
    if (!node.alive) continue;
    ob::State* s = si_->allocState();
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    p.head(d) = graph_->state(static_cast<int>(n)).head(d);
    ompl_bridge::fromPosition(p, d, s);
    states[n] = s;
    ob::PlannerDataVertex v(s, tag(static_cast<int>(n)));
    if (static_cast<int>(n) == topo.root())
      data.addStartVertex(v);
    else if (static_cast<int>(n) == topo.goal())
      data.addGoalVertex(v);
    else
      data.addVertex(v);
  }
  for (std::size_t e = 0; e < topo.edges().size(); ++e) {
    const auto& edge = topo.edge(e);
    if (!edge.alive) continue;
    // Edge weights in the problem's objective (as the reported costs), not the factor cost.
    data.addEdge(ob::PlannerDataVertex(states[edge.from], tag(edge.from)),
                 ob::PlannerDataVertex(states[edge.to], tag(edge.to)), ob::PlannerDataEdge(),
                 obj->motionCost(states[edge.from], states[edge.to]));
  }
  // PlannerData keeps state pointers; let it own copies so ours can go.
  data.decoupleFromPlanner();
  for (ob::State* s : states) {
    if (s) si_->freeState(s);
  }
  data.properties["iterations INTEGER"] = std::to_string(total_iterations_.load());
  data.properties["cost REAL"] = std::to_string(last_cost_.load());
  data.properties["graph cost REAL"] =
      graph_->best().nodes.empty() ? "inf" : std::to_string(graph_->best().cost);
  data.properties["feasible BOOLEAN"] = last_feasible_ ? "1" : "0";
}

}  // namespace posh::planners
