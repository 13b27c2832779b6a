#include "posh/graph/TrajectoryGraph.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "posh/factors/GpPriorFactor.h"
#include "posh/factors/PriorFactor.h"
#include "posh/factors/SpeedLimitFactor.h"
#include "posh/factors/WorkspaceBoundsFactor.h"
#include "posh/gp/GpMath.h"
#include "posh/graph/PlannerParameters.h"
#include "posh/homotopy/HSignature.h"
#include "posh/util/Limits.h"

namespace posh::graph {

namespace {
// Room around the graph's nodes in which its queries are prepared [m] (prepareQueryTimes).
constexpr double kQueryBoxRoom = 1.0;
// Pruned variables are kept (factor-free) until they are this fraction of all variables; see
// TrajectoryGraph::retired_. A committed step prunes a few nodes; GPMPGraph collapsing to one
// chain prunes most of them and so removes them at once.
constexpr double kRetiredFraction = 0.25;

// Largest damping a replan starts with (optimize()): the converged lambdas of the forest replans
// are 1e-5 to 1e-1.
constexpr double kWarmLambdaMax = 1.0;
}  // namespace

using Eigen::VectorXd;

namespace {

// Calls f(std::integral_constant<int, D>) with D = dimension (2 or 3), so dimension-templated
// code is written once: forDimension(dim_, [&](auto d) { constexpr int D = decltype(d)::value; });
template <class F>
decltype(auto) forDimension(int dimension, F&& f) {
  if (dimension == 2) return f(std::integral_constant<int, 2>{});
  return f(std::integral_constant<int, 3>{});
}

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("TrajectoryGraph: " + what);
}

// Positions of a polyline resampled at `count` + 1 equally spaced arc-length fractions.
std::vector<VectorXd> resample(const std::vector<VectorXd>& poly, int count) {
  std::vector<double> arc(poly.size(), 0.0);
  for (std::size_t i = 1; i < poly.size(); ++i)
    arc[i] = arc[i - 1] + (poly[i] - poly[i - 1]).norm();
  std::vector<VectorXd> out;
  std::size_t seg = 0;
  for (int k = 0; k <= count; ++k) {
    const double s = arc.back() * k / count;
    while (seg + 2 < poly.size() && arc[seg + 1] < s) ++seg;
    const double len = arc[seg + 1] - arc[seg];
    const double f = len > 0 ? std::clamp((s - arc[seg]) / len, 0.0, 1.0) : 0.0;
    out.push_back(poly[seg] + f * (poly[seg + 1] - poly[seg]));
  }
  return out;
}

}  // namespace

TrajectoryGraph::TrajectoryGraph(TrajectoryGraphSettings settings, int dimension,
                                 const distance::DistanceSource* source)
    : settings_(std::move(settings)), dim_(dimension) {
  const auto& s = settings_;
  require(dimension == 2 || dimension == 3, "dimension must be 2 or 3");
  require(source != nullptr, "a distance source is required");
  // The planner parameters among the settings, with the planners' own ranges.
  PlannerSettings as_planner;
  as_planner.graph = s;
  const std::string parameter_error = checkPlannerSettings(as_planner);
  require(parameter_error.empty(), parameter_error);
  // Settings the planners derive rather than take as parameters.
  require(s.support_states >= 2 && s.support_states <= util::kMaxSupportStates,
          "support_states must be in [2, " + std::to_string(util::kMaxSupportStates) + "]");
  require(s.dt > 0 && std::isfinite(s.dt), "dt must be > 0");
  require(s.robot_radius >= 0 && std::isfinite(s.robot_radius), "robot_radius must be >= 0");
  require(s.fix_sigma > 0 && s.goal_sigma > 0, "prior sigmas must be > 0");
  require(s.max_obstacles >= 1, "max_obstacles must be >= 1");
  query_ = std::make_shared<factors::ObstacleQuery>();
  query_->source = source;
  query_->robot_radius = s.robot_radius;
  query_->safety_distance = s.safety_distance;
  query_->sigma = s.obstacle_sigma;
  query_->time_aware = s.time_aware;
  query_->growth = s.prediction_growth;
  query_->growth_cap = s.prediction_growth_cap;
  forDimension(dimension, [&](auto d) {
    constexpr int D = decltype(d)::value;
    auto& interpolators = interpolatorsOf<D>();
    interpolators.reserve(static_cast<std::size_t>(s.check_inter));
    for (int k = 1; k <= s.check_inter; ++k) {
      const double tau = k * s.dt / (s.check_inter + 1);
      interpolators.push_back(std::make_shared<const gp::GpInterpolator<D>>(tau, s.dt));
    }
    const gp::SpaceMatrix<D> qc = s.qc * gp::SpaceMatrix<D>::Identity();
    gp_chain_prototype_ = std::make_shared<factors::GpPriorFactor<D>>(0, 1, s.dt, qc, 1.0);
    gp_cross_prototype_ =
        std::make_shared<factors::GpPriorFactor<D>>(0, 1, s.dt, qc, s.interconnect_noise);
  });
  lm_ = std::make_unique<solver::LevenbergMarquardt>(s.lm);
}

TrajectoryGraph::~TrajectoryGraph() = default;

InitialShape::InitialShape(const VectorXd& start, const VectorXd& goal, int chain, int chains,
                           double ellipse_ratio, double total_time)
    : p0_(start), axis_(goal - start), total_(total_time) {
  const int d = static_cast<int>(start.size());
  half_ = 0.5 * axis_.norm();
  u_ = axis_.norm() > 1e-12 ? VectorXd(axis_ / axis_.norm()) : VectorXd(VectorXd::Unit(d, 0));
  // A direction normal to the start-goal axis (in the xy plane when there is one).
  normal_ = VectorXd::Zero(d);
  normal_[0] = -u_[1];
  normal_[1] = u_[0];
  if (normal_.norm() < 1e-9) normal_ = VectorXd::Unit(d, 0);
  normal_.normalize();
  straight_ = chains == 1;
  b_ = straight_ ? 0.0
                 : ellipse_ratio * half_ * (-1.0 + 2.0 * chain / static_cast<double>(chains - 1));
}

void InitialShape::at(double s, VectorXd& p, VectorXd& v) const {
  if (straight_) {
    // GPMP2: the straight line at constant velocity.
    p = p0_ + axis_ * s;
    v = axis_ / total_;
    return;
  }
  // Half-ellipse from start to goal with minor radius b (b = 0: the straight line), traversed
  // with a smoothstep time profile so the robot leaves the start and reaches the goal at rest,
  // as the start (v = 0 at t = 0) and goal priors ask.
  const double theta = M_PI * s * s * (3.0 - 2.0 * s);
  const double theta_rate = M_PI * 6.0 * s * (1.0 - s) / total_;  // d theta / dt [1/s]
  const VectorXd mid = p0_ + 0.5 * axis_;
  p = mid - half_ * std::cos(theta) * u_ + b_ * std::sin(theta) * normal_;
  v = theta_rate * (half_ * std::sin(theta) * u_ + b_ * std::cos(theta) * normal_);
}

std::vector<VectorXd> InitialShape::positions(int layers) const {
  std::vector<VectorXd> out(static_cast<std::size_t>(layers) + 1);
  VectorXd v;
  for (int j = 0; j <= layers; ++j) at(static_cast<double>(j) / layers, out[j], v);
  return out;
}

void TrajectoryGraph::initialValues(const VectorXd& start_state, const VectorXd& goal,
                                    const std::vector<std::vector<VectorXd>>* seeds,
                                    SeedTiming timing, const VectorXd& goal_velocity,
                                    std::vector<VectorXd>& values) const {
  const int n = settings_.support_states;
  const int d = dim_;
  const VectorXd p0 = start_state.head(d);
  const double total = n * settings_.dt;
  values.assign(topology_->nodes().size(), VectorXd::Zero(2 * d));
  const int chains = topology_->chains();
  for (int c = 0; c < chains; ++c) {
    const InitialShape shape(p0, goal, c, chains, settings_.ellipse_ratio, total);
    std::vector<VectorXd> seed_points;
    if (seeds != nullptr && c < static_cast<int>(seeds->size()) && (*seeds)[c].size() >= 2) {
      const auto& seed = (*seeds)[c];
      require(timing == SeedTiming::ArcLength || static_cast<int>(seed.size()) == n + 1,
              "a timed seed needs one position per layer (" + std::to_string(n + 1) + "), not " +
                  std::to_string(seed.size()));
      seed_points = timing == SeedTiming::PerLayer ? seed : resample(seed, n);
    }
    for (int j = 1; j < n; ++j) {
      const int node = topology_->chainNode(c, j);
      VectorXd p(d), v(d);
      if (!seed_points.empty()) {
        p = seed_points[j];
        v = (seed_points[j + 1] - seed_points[j - 1]) / (2.0 * settings_.dt);
      } else {
        shape.at(static_cast<double>(j) / n, p, v);
      }
      values[node] << p, v;
    }
  }
  values[topology_->root()] = start_state;
  values[topology_->goal()] << goal,
      goal_velocity.size() == d ? goal_velocity : VectorXd(VectorXd::Zero(d));
}

bool TrajectoryGraph::build(const VectorXd& start_state, const VectorXd& goal, double time,
                            const std::vector<std::vector<VectorXd>>* seeds,
                            const std::function<bool()>& should_stop, SeedTiming timing,
                            const VectorXd& goal_velocity) {
  require(start_state.size() == 2 * dim_ && start_state.allFinite(),
          "start state must have 2 * dimension finite entries");
  require(goal.size() == dim_ && goal.allFinite(), "goal must have dimension finite entries");
  topology_ = std::make_unique<ChainGraph>(settings_.chains, settings_.support_states,
                                           settings_.interconnect_ratio);
  problem_ = std::make_unique<solver::Problem>(2 * dim_);
  optimized_ = false;
  query_->time = time;
  std::vector<VectorXd> values;
  require(goal_velocity.size() == 0 || (goal_velocity.size() == dim_ && goal_velocity.allFinite()),
          "goal velocity must be empty or have dimension finite entries");
  initialValues(start_state, goal, seeds, timing, goal_velocity, values);
  for (std::size_t i = 0; i < values.size(); ++i) problem_->addVariable(i, values[i]);

  // Per node an obstacle, a bounds and a speed factor, per edge a GP prior and check_inter hinges,
  // plus the start and goal priors.
  problem_->reserveFactors(
      3 * topology_->nodes().size() +
      topology_->edges().size() * (1 + static_cast<std::size_t>(settings_.check_inter)) + 2);
  node_factors_.assign(topology_->nodes().size(), {});
  edge_factors_.assign(topology_->edges().size(), {});
  node_obstacle_.assign(topology_->nodes().size(), nullptr);
  edge_obstacle_.assign(topology_->edges().size(), {});
  // Polled every 64 nodes / edges: about 10-50 us of factor construction between polls.
  auto cancelled = [&](std::size_t i) {
    if (!should_stop || (i & 63u) != 0 || !should_stop()) return false;
    topology_.reset();
    problem_.reset();
    return true;
  };
  for (std::size_t n = 0; n < topology_->nodes().size(); ++n) {
    if (cancelled(n)) return false;
    addNodeFactors(static_cast<int>(n));
  }
  for (std::size_t e = 0; e < topology_->edges().size(); ++e) {
    if (cancelled(e)) return false;
    addEdgeFactors(static_cast<int>(e));
  }
  const int root = topology_->root();
  node_factors_[root].prior = problem_->addFactor(
      std::make_shared<factors::PriorFactor>(root, start_state, settings_.fix_sigma));
  edge_cost_.assign(topology_->edges().size(), 0.0);
  edge_feasible_.assign(topology_->edges().size(), 0);
  edge_clear_of_static_.assign(topology_->edges().size(), 0);
  retired_.clear();
  error_scratch_.assign(std::max(2 * dim_, settings_.max_obstacles), 0.0);
  best_ = {};
  incumbent_ = {};
  switch_held_ = false;
  return true;
}

void TrajectoryGraph::addNodeFactors(int node) {
  const int root = topology_->root();
  if (node == root) return;  // the start prior pins it; see build() and commit()
  const double offset = (topology_->node(node).layer - rootLayer()) * settings_.dt;
  const std::shared_ptr<factors::ObstacleFactorBase> f =
      forDimension(dim_, [&](auto d) -> std::shared_ptr<factors::ObstacleFactorBase> {
        return std::make_shared<factors::ObstacleFactor<decltype(d)::value>>(
            node, query_, offset, settings_.max_obstacles);
      });
  node_obstacle_[node] = f;
  node_factors_[node].obstacle = problem_->addFactor(f);
  if (node != topology_->goal() && (settings_.lower.head(dim_).array() > -1e299).all() &&
      (settings_.upper.head(dim_).array() < 1e299).all()) {
    const double margin = settings_.robot_radius + settings_.safety_distance;
    node_factors_[node].bounds = problem_->addFactor(
        forDimension(dim_, [&](auto d) -> std::shared_ptr<const solver::Factor> {
          return std::make_shared<factors::WorkspaceBoundsFactor<decltype(d)::value>>(
              node, settings_.lower, settings_.upper, margin, settings_.obstacle_sigma);
        }));
  }
  if (settings_.max_speed > 0) {
    // The obstacle hinge's weight per time step: sigma_obs / dt [m/s]. The hinge starts at
    // kSpeedHingeFraction of the limit, as the obstacle hinge starts eps beyond the robot
    // radius: the optimum of a soft constraint lies past its threshold, and edges are judged
    // against the limit itself (withinSpeed).
    const double sigma = settings_.obstacle_sigma / settings_.dt;
    node_factors_[node].speed = problem_->addFactor(
        forDimension(dim_, [&](auto d) -> std::shared_ptr<const solver::Factor> {
          return std::make_shared<factors::SpeedLimitFactor<decltype(d)::value>>(
              node, kSpeedHingeFraction * settings_.max_speed, sigma);
        }));
  }
  if (node == topology_->goal()) {
    // At the goal as initialised: at rest, or a window end's velocity.
    const VectorXd goal_state = problem_->value(node);
    node_factors_[node].prior = problem_->addFactor(
        std::make_shared<factors::PriorFactor>(node, goal_state, settings_.goal_sigma));
  }
}

void TrajectoryGraph::addEdgeFactors(int edge) {
  const GraphEdge& e = topology_->edge(edge);
  const double dt = settings_.dt;
  const double offset = (topology_->node(e.from).layer - rootLayer()) * dt;
  EdgeFactors& ef = edge_factors_[edge];
  const solver::Factor& prototype = e.cross ? *gp_cross_prototype_ : *gp_chain_prototype_;
  ef.gp_factor = forDimension(dim_, [&](auto d) -> std::shared_ptr<const solver::Factor> {
    constexpr int D = decltype(d)::value;
    return std::make_shared<factors::GpPriorFactor<D>>(
        e.from, e.to, static_cast<const factors::GpPriorFactor<D>&>(prototype));
  });
  ef.gp = problem_->addFactor(ef.gp_factor);
  edge_obstacle_[edge].reserve(static_cast<std::size_t>(settings_.check_inter));
  ef.interpolated.reserve(static_cast<std::size_t>(settings_.check_inter));
  for (int k = 1; k <= settings_.check_inter; ++k) {
    // Lambda and Psi depend only on tau and dt (a scale of Qc cancels), so every edge shares
    // the check_inter interpolators made in the constructor.
    const std::size_t i = static_cast<std::size_t>(k - 1);
    const std::shared_ptr<factors::ObstacleFactorBase> f =
        forDimension(dim_, [&](auto d) -> std::shared_ptr<factors::ObstacleFactorBase> {
          constexpr int D = decltype(d)::value;
          return std::make_shared<factors::InterpolatedObstacleFactor<D>>(
              e.from, e.to, query_, interpolatorsOf<D>()[i], offset, settings_.max_obstacles);
        });
    edge_obstacle_[edge].push_back(f);
    ef.interpolated.push_back(problem_->addFactor(f));
  }
}

solver::LevenbergMarquardtSummary TrajectoryGraph::optimize(
    const std::function<bool()>& should_stop) {
  if (!built()) throw std::logic_error("TrajectoryGraph::optimize before build");
  solver::LevenbergMarquardtOptions options = lm_->options();
  options.should_stop = should_stop;
  options.relative_tolerance =
      optimized_ ? settings_.replan_relative_tolerance : settings_.lm.relative_tolerance;
  // warm_damping: a replan starts at the damping the last optimisation converged with instead
  // of at lm.lambda_initial, from which its first steps were often rejected while lambda climbed
  // back (docs/performance.md, "Replan damping").
  options.lambda_initial = settings_.lm.lambda_initial;
  if (settings_.warm_damping && optimized_ && warm_lambda_ > options.lambda_initial) {
    options.lambda_initial = std::min(warm_lambda_, kWarmLambdaMax);
  }
  lm_->setOptions(options);
  optimized_ = true;
  prepareQueryTimes();
  const solver::LevenbergMarquardtSummary summary = lm_->optimize(*problem_);
  // Only a converged lambda says something about the problem (one that ended at lambda_max
  // would make the next replan overflow at once).
  warm_lambda_ = summary.converged() ? summary.final_lambda : 0.0;
  return summary;
}

void TrajectoryGraph::prepareQueryTimes() {
  // Paper mode: every factor queries query_->time, which the source caches on its own.
  if (!settings_.time_aware) return;
  // The times the obstacle factors will query, computed with the factors' own expressions
  // (queryTime(offset), offset = layer offset [+ tau]) so that they match to the bit.
  query_times_.clear();
  const int root_layer = rootLayer();
  for (int layer = root_layer; layer <= settings_.support_states; ++layer) {
    const double offset = (layer - root_layer) * settings_.dt;
    query_times_.push_back(query_->queryTime(offset));
    for (const auto& g : interpolators2_)
      query_times_.push_back(query_->queryTime(offset + g->tau()));
    for (const auto& g : interpolators3_)
      query_times_.push_back(query_->queryTime(offset + g->tau()));
  }
  // Where the queries will be: around the alive nodes, with room for the interpolated points
  // and the optimiser's steps (a query outside the box is still exact, only slower). The
  // source then prepares what is near the graph, not the whole scene: a receding horizon's
  // step costs the same on a long route as on a short one.
  Eigen::Vector3d lo, hi;
  aliveBox(lo, hi);
  const double room = kQueryBoxRoom + settings_.max_speed * settings_.dt;
  lo.array() -= room;
  hi.array() += room;
  query_->source->prepareTimesNear(query_times_, query_->maxCutoff(), lo, hi);
}

double TrajectoryGraph::factorCost(solver::FactorId id) const {
  if (id == solver::kInvalidFactorId) return 0.0;
  const auto factor = problem_->factor(id);
  const double* x[solver::Factor::kMaxKeys];
  const auto& keys = factor->keys();
  for (std::size_t k = 0; k < keys.size(); ++k) x[k] = problem_->value(keys[k]).data();
  return factorCost(*factor, x);
}

double TrajectoryGraph::factorCost(const solver::Factor& factor, const double* const* x) const {
  if (static_cast<int>(error_scratch_.size()) < factor.maxRows()) {
    error_scratch_.resize(factor.maxRows());
  }
  const int rows = factor.evaluate(x, 2 * dim_, error_scratch_.data(), nullptr);
  double sum = 0.0;
  for (int r = 0; r < rows; ++r) sum += error_scratch_[r] * error_scratch_[r];
  return 0.5 * sum;
}

bool TrajectoryGraph::withinSpeed(const double* from, const double* to) const {
  if (!(settings_.max_speed > 0.0)) return true;
  double squared = 0.0;
  for (int k = 0; k < dim_; ++k) squared += (to[k] - from[k]) * (to[k] - from[k]);
  // A relative slack of 1e-9 so that an edge at exactly the limit stays feasible.
  const double reach = settings_.max_speed * settings_.dt * (1.0 + 1e-9);
  return squared <= reach * reach;
}

bool TrajectoryGraph::inBounds(const Eigen::Vector3d& p) const {
  for (int k = 0; k < dim_; ++k) {
    if (!(p[k] >= settings_.lower[k] && p[k] <= settings_.upper[k])) return false;
  }
  return true;
}

const GraphPath& TrajectoryGraph::updateBestPath() {
  return *updateBestPath(std::function<bool()>());
}

const GraphPath* TrajectoryGraph::updateBestPath(const std::function<bool()>& should_stop) {
  if (!built()) throw std::logic_error("TrajectoryGraph::updateBestPath before build");
  // Every 8 nodes / edges: an edge is check_inter distance queries, tens of microseconds in a
  // cluttered scene.
  auto stop = [&should_stop](std::size_t i) {
    return should_stop && (i & 7u) == 0 && should_stop();
  };
  // One distance query per hinge point gives both its cost and its collision check (a point is
  // in collision when some obstacle is closer than the robot radius, docs/design.md §3, and the
  // factor's cut-off r + eps is never below r). Node terms are computed once per node, not once
  // per incoming edge. Costs are summed in the same order as the factors' own costs, so edge
  // costs are what the optimiser minimised, to the bit.
  prepareQueryTimes();  // free when optimize() prepared the same times
  const solver::Values& values = problem_->values();
  const int block = 2 * dim_;
  const double* base = values.data().data();
  const double radius = settings_.robot_radius;
  const std::size_t nodes = topology_->nodes().size();
  node_hinge_cost_.assign(nodes, 0.0);
  node_feasible_.assign(nodes, 0);
  // Per node: its position and its clearance from the static obstacles beyond the robot radius
  // (a lower bound, from its hinge's query; the root, which has no hinge, is queried below).
  node_static_clearance_.assign(nodes, 0.0);
  node_point_.assign(nodes, Eigen::Vector3d::Zero());
  node_values_.assign(nodes, nullptr);
  for (std::size_t n = 0; n < nodes; ++n) {
    if (!topology_->node(n).alive) continue;
    node_values_[n] = base + values.slot(n) * block;
    for (int a = 0; a < dim_; ++a) node_point_[n][a] = node_values_[n][a];
  }
  for (std::size_t n = 0; n < nodes; ++n) {
    if (stop(n)) return nullptr;
    if (!topology_->node(n).alive || !node_obstacle_[n]) continue;
    const double* x[1] = {node_values_[n]};
    const factors::HingeCost h = node_obstacle_[n]->evaluateCost(x);
    node_hinge_cost_[n] = h.cost;
    node_feasible_[n] = h.min_distance >= radius && inBounds(h.point) ? 1 : 0;
    node_static_clearance_[n] = inBounds(h.point) ? h.static_distance_bound - radius : -1.0;
  }
  {
    // The root has no obstacle factor (its prior pins it).
    const auto root = static_cast<std::size_t>(topology_->root());
    node_static_clearance_[root] = staticClearance(node_point_[root], query_->cutoff());
  }
  for (std::size_t e = 0; e < topology_->edges().size(); ++e) {
    if (stop(e)) return nullptr;
    const GraphEdge& edge = topology_->edge(e);
    if (!edge.alive) continue;
    const EdgeFactors& ef = edge_factors_[e];
    const double* x[2] = {node_values_[static_cast<std::size_t>(edge.from)],
                          node_values_[static_cast<std::size_t>(edge.to)]};
    double cost = ef.gp_factor ? factorCost(*ef.gp_factor, x) : 0.0;
    bool ok = node_feasible_[edge.to] != 0 && withinSpeed(x[0], x[1]);
    // Clear of static obstacles when the straight pieces between consecutive hinge points
    // (from the edge's start to its end) are (staticClearPiece). The check points alone prove
    // nothing about an edge long enough to jump a wall between them (an edge over the speed
    // limit between two chains, passage family seed 10).
    Eigen::Vector3d last = node_point_[static_cast<std::size_t>(edge.from)];
    double last_clearance = node_static_clearance_[static_cast<std::size_t>(edge.from)];
    const auto covered = [&](const Eigen::Vector3d& p, double clearance) {
      const bool ok_piece = staticClearPiece(last, last_clearance, p, clearance);
      last = p;
      last_clearance = clearance;
      return ok_piece;
    };
    bool clear = true;
    for (const auto& f : edge_obstacle_[e]) {
      const factors::HingeCost h = f->evaluateCost(x);
      cost += h.cost;
      ok = ok && h.min_distance >= radius && inBounds(h.point);
      clear =
          covered(h.point, inBounds(h.point) ? h.static_distance_bound - radius : -1.0) && clear;
    }
    clear = covered(node_point_[static_cast<std::size_t>(edge.to)],
                    node_static_clearance_[static_cast<std::size_t>(edge.to)]) &&
            clear;
    cost += node_hinge_cost_[edge.to];
    cost += factorCost(node_factors_[edge.to].prior);
    edge_cost_[e] = std::isfinite(cost) ? cost : 1e300;
    edge_feasible_[e] = ok ? 1 : 0;
    edge_clear_of_static_[e] = ok || clear ? 1 : 0;
  }
  best_ = holdClass(bestPath(*topology_, edge_cost_, edge_feasible_, &edge_clear_of_static_));
  return &best_;
}

double TrajectoryGraph::staticClearance(const Eigen::Vector3d& p, double cutoff) const {
  if (!inBounds(p)) return -1.0;
  if (!source().hasStaticObstacles()) return std::numeric_limits<double>::infinity();
  source().distances(p, cutoff, time(), static_hits_);
  double bound = cutoff;
  for (const auto& h : static_hits_) {
    if (source().isStatic(h.obstacle)) bound = std::min(bound, h.distance);
  }
  return bound - settings_.robot_radius;
}

bool TrajectoryGraph::staticClearPiece(const Eigen::Vector3d& p, double p_clearance,
                                       const Eigen::Vector3d& q, double q_clearance,
                                       int depth) const {
  // A point with clearance c (beyond the robot radius, from every static obstacle) proves the
  // ball of radius c around it free for the robot's centre, so two balls that meet cover the
  // piece between their centres. Otherwise the piece is halved and its midpoint queried, down
  // to 1/16 of it: a graph's pieces are a fraction of an edge, and a tight gap between walls
  // leaves balls too small to meet at first.
  if (!(p_clearance >= 0.0) || !(q_clearance >= 0.0)) return false;
  const double length = (q - p).norm();
  if (length <= p_clearance + q_clearance) return true;
  if (depth >= 4) return false;
  const Eigen::Vector3d mid = 0.5 * (p + q);
  const double m_clearance =
      staticClearance(mid, settings_.robot_radius + std::max(settings_.safety_distance, length));
  return staticClearPiece(p, p_clearance, mid, m_clearance, depth + 1) &&
         staticClearPiece(mid, m_clearance, q, q_clearance, depth + 1);
}

bool TrajectoryGraph::incumbentUses(int chain) const {
  for (int n : incumbent_.nodes) {
    if (topology_->node(n).chain == chain) return true;
  }
  return false;
}

void TrajectoryGraph::aliveBox(Eigen::Vector3d& lo, Eigen::Vector3d& hi) const {
  lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  hi = -lo;
  for (std::size_t n = 0; n < topology_->nodes().size(); ++n) {
    if (!topology_->node(n).alive) continue;
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    p.head(dim_) = problem_->value(n).head(dim_);
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
}

bool TrajectoryGraph::classObstacles(std::vector<distance::ObstacleDisc>& out) const {
  Eigen::Vector3d lo, hi;
  aliveBox(lo, hi);
  const double widen = 0.5 * (problem_->value(topology_->goal()).head<2>() -
                              problem_->value(topology_->root()).head<2>())
                                 .norm();
  lo.array() -= widen;
  hi.array() += widen;
  // The source poses only the obstacles near the box (SceneDistance: through their reachable
  // regions), so the cost follows the window, not the route.
  return source().obstacleDiscsNear(time(), lo, hi, out);
}

void TrajectoryGraph::pathPlanar(const GraphPath& path, std::vector<Eigen::Vector2d>& out) const {
  out.clear();
  for (int n : path.nodes) out.push_back(problem_->value(n).head<2>());
}

GraphPath TrajectoryGraph::holdClass(GraphPath candidate) {
  switch_held_ = false;
  if (!(settings_.switch_margin > 0.0) || dim_ != 2 || incumbent_.nodes.size() < 2 ||
      candidate.nodes.empty() || candidate.nodes == incumbent_.nodes) {
    return candidate;
  }
  // The incumbent at the current values: still alive from the root (class keeping may have
  // removed its chain), with this update's edge costs and feasibility.
  if (incumbent_.nodes.front() != topology_->root() ||
      incumbent_.nodes.back() != topology_->goal()) {
    return candidate;
  }
  GraphPath kept = incumbent_;
  kept.cost = 0.0;
  kept.feasible = true;
  kept.clear_of_static = true;
  for (int e : kept.edges) {
    if (!topology_->edge(e).alive) return candidate;
    kept.cost += edge_cost_[e];
    kept.feasible = kept.feasible && edge_feasible_[e] != 0;
    kept.clear_of_static = kept.clear_of_static && edge_clear_of_static_[e] != 0;
  }
  for (int n : kept.nodes) {
    if (!topology_->node(n).alive) return candidate;
  }
  // Feasibility first, as bestPath() ranks: a feasible candidate beats an infeasible incumbent,
  // one clear of static obstacles an incumbent through a wall.
  if (candidate.feasible && !kept.feasible) return candidate;
  if (candidate.clear_of_static && !kept.clear_of_static) return candidate;
  if (!(candidate.cost < (1.0 - settings_.switch_margin) * kept.cost) && classObstacles(discs_)) {
    centres_.clear();
    for (const auto& d : discs_) centres_.push_back(d.centre.head<2>());
    pathPlanar(candidate, planar_);
    const homotopy::Word candidate_word = homotopy::signature(planar_, centres_);
    pathPlanar(kept, planar_);
    if (homotopy::signature(planar_, centres_) != candidate_word) {
      switch_held_ = true;
      return kept;
    }
  }
  return candidate;
}

void TrajectoryGraph::applyRemoval(const ChainGraph::Removed& removed) {
  // Variables of pruned nodes: their factors go now; the variables themselves (free, with zero
  // gradient, so the optimiser does not move them) only once there are enough of them to be
  // worth a new pattern and analysis. Mathematically the same problem either way.
  std::vector<solver::Key> keys(removed.nodes.begin(), removed.nodes.end());
  problem_->removeFactorsTouching(keys);
  retired_.insert(retired_.end(), keys.begin(), keys.end());
  if (static_cast<double>(retired_.size()) >
      kRetiredFraction * static_cast<double>(problem_->numVariables())) {
    problem_->removeVariables(retired_);
    retired_.clear();
  }
  for (int n : removed.nodes) {
    node_factors_[n] = {};
    node_obstacle_[n] = nullptr;
  }
  for (int e : removed.edges) {
    // Edges removed between two surviving nodes still own factors.
    if (problem_->hasFactor(edge_factors_[e].gp)) problem_->removeFactor(edge_factors_[e].gp);
    for (auto id : edge_factors_[e].interpolated) {
      if (problem_->hasFactor(id)) problem_->removeFactor(id);
    }
    edge_factors_[e] = {};
    edge_obstacle_[e].clear();
  }
}

void TrajectoryGraph::refreshTimeOffsets() {
  const int root_layer = rootLayer();
  for (std::size_t n = 0; n < node_obstacle_.size(); ++n) {
    if (node_obstacle_[n]) {
      node_obstacle_[n]->setTimeOffset((topology_->node(n).layer - root_layer) * settings_.dt);
    }
  }
  for (std::size_t e = 0; e < edge_obstacle_.size(); ++e) {
    if (edge_obstacle_[e].empty()) continue;
    const double offset =
        (topology_->node(topology_->edge(e).from).layer - root_layer) * settings_.dt;
    for (auto& f : edge_obstacle_[e]) f->setTimeOffset(offset);
  }
}

void TrajectoryGraph::commit(const VectorXd& measured_state, double time) {
  if (!built() || best_.nodes.size() < 2) {
    throw std::logic_error("TrajectoryGraph::commit needs a best path (call updateBestPath)");
  }
  require(measured_state.size() == 2 * dim_ && measured_state.allFinite(),
          "measured state must have 2 * dimension finite entries");
  const int next = best_.nodes[1];
  const int old_root = topology_->root();
  if (problem_->hasFactor(node_factors_[old_root].prior)) {
    problem_->removeFactor(node_factors_[old_root].prior);
  }
  applyRemoval(topology_->advanceRoot(next));
  // The new root is pinned to the measured state; its hinges would only fight the prior.
  if (node_factors_[next].obstacle != solver::kInvalidFactorId) {
    problem_->removeFactor(node_factors_[next].obstacle);
    node_factors_[next].obstacle = solver::kInvalidFactorId;
    node_obstacle_[next] = nullptr;
  }
  if (node_factors_[next].bounds != solver::kInvalidFactorId) {
    problem_->removeFactor(node_factors_[next].bounds);
    node_factors_[next].bounds = solver::kInvalidFactorId;
  }
  if (node_factors_[next].speed != solver::kInvalidFactorId) {
    problem_->removeFactor(node_factors_[next].speed);
    node_factors_[next].speed = solver::kInvalidFactorId;
  }
  if (next == topology_->goal() && node_factors_[next].prior != solver::kInvalidFactorId) {
    problem_->removeFactor(node_factors_[next].prior);
  }
  problem_->value(next) = measured_state;
  node_factors_[next].prior = problem_->addFactor(
      std::make_shared<factors::PriorFactor>(next, measured_state, settings_.fix_sigma));
  query_->time = time;
  refreshTimeOffsets();
  // What is left of the committed path is the incumbent of the class hysteresis.
  incumbent_ = {};
  if (settings_.switch_margin > 0.0) {
    incumbent_.nodes.assign(best_.nodes.begin() + 1, best_.nodes.end());
    incumbent_.edges.assign(best_.edges.begin() + 1, best_.edges.end());
  }
  best_ = {};
}

void TrajectoryGraph::collapseToBest() {
  if (!built() || best_.nodes.size() < 2) {
    throw std::logic_error("TrajectoryGraph::collapseToBest needs a best path");
  }
  applyRemoval(topology_->collapseTo(best_.nodes));
}

void TrajectoryGraph::growPerElementArrays() {
  const std::size_t nodes = topology_->nodes().size();
  const std::size_t edges = topology_->edges().size();
  node_factors_.resize(nodes);
  node_obstacle_.resize(nodes);
  edge_factors_.resize(edges);
  edge_obstacle_.resize(edges);
  edge_cost_.resize(edges, 0.0);
  edge_feasible_.resize(edges, 0);
  edge_clear_of_static_.resize(edges, 0);
}

ChainGraph::Added TrajectoryGraph::addChain(const std::vector<VectorXd>& layer_positions,
                                            const std::vector<int>& neighbours) {
  if (!built()) throw std::logic_error("TrajectoryGraph::addChain before build");
  const int k = rootLayer();
  require(static_cast<int>(layer_positions.size()) == settings_.support_states - k + 1,
          "addChain needs one position per layer from the root to the goal");
  for (const auto& p : layer_positions) {
    require(p.size() == dim_ && p.allFinite(), "addChain positions must be finite, of dimension D");
  }
  ChainGraph::Added added = topology_->addChain(neighbours);
  growPerElementArrays();
  VectorXd x(2 * dim_);
  for (std::size_t i = 0; i < added.nodes.size(); ++i) {
    // Entry i + 1 is the node's layer (entry 0 is the root's).
    x << layer_positions[i + 1],
        (layer_positions[i + 2] - layer_positions[i]) / (2.0 * settings_.dt);
    problem_->addVariable(added.nodes[i], x);
  }
  for (int n : added.nodes) addNodeFactors(n);
  for (int e : added.edges) addEdgeFactors(e);
  best_ = {};
  return added;
}

void TrajectoryGraph::extendGoal(const VectorXd& goal, const VectorXd& goal_velocity) {
  if (!built()) throw std::logic_error("TrajectoryGraph::extendGoal before build");
  if (atGoal()) throw std::logic_error("TrajectoryGraph::extendGoal: the root is the goal");
  require(goal.size() == dim_ && goal.allFinite() && goal_velocity.size() == dim_ &&
              goal_velocity.allFinite(),
          "extendGoal needs a finite goal and velocity of dimension D");
  require(settings_.support_states + 1 <= util::kMaxSupportStates,
          "extendGoal: more than " + std::to_string(util::kMaxSupportStates) + " layers");
  const int goal_node = topology_->goal();
  const VectorXd old_goal = problem_->value(goal_node);
  const ChainGraph::Extended ext = topology_->extendGoal();
  settings_.support_states = topology_->layers();
  ChainGraph::Removed removed;
  removed.edges = ext.removed_edges;
  applyRemoval(removed);
  growPerElementArrays();
  for (int n : ext.nodes) problem_->addVariable(n, old_goal);
  // The goal one layer later, with its prior at the new state.
  problem_->value(goal_node) << goal, goal_velocity;
  if (node_factors_[goal_node].prior != solver::kInvalidFactorId) {
    problem_->removeFactor(node_factors_[goal_node].prior);
  }
  VectorXd goal_state(2 * dim_);
  goal_state << goal, goal_velocity;
  node_factors_[goal_node].prior = problem_->addFactor(
      std::make_shared<factors::PriorFactor>(goal_node, goal_state, settings_.goal_sigma));
  for (int n : ext.nodes) addNodeFactors(n);
  for (int e : ext.edges) addEdgeFactors(e);
  refreshTimeOffsets();
  // The class hysteresis's incumbent ran into the goal: now through its chain's new node.
  if (incumbent_.nodes.size() >= 2 && incumbent_.nodes.back() == goal_node) {
    const int prev = incumbent_.nodes[incumbent_.nodes.size() - 2];
    const int chain = topology_->node(prev).chain;
    const int added = topology_->chainNode(chain, topology_->layers() - 1);
    const int a = topology_->findEdge(prev, added), b = topology_->findEdge(added, goal_node);
    if (chain >= 0 && added >= 0 && a >= 0 && b >= 0) {
      incumbent_.nodes.back() = added;
      incumbent_.nodes.push_back(goal_node);
      incumbent_.edges.back() = a;
      incumbent_.edges.push_back(b);
    } else {
      incumbent_ = {};
    }
  }
  best_ = {};
}

void TrajectoryGraph::removeChain(int chain) {
  if (!built()) throw std::logic_error("TrajectoryGraph::removeChain before build");
  applyRemoval(topology_->removeChain(chain));
  best_ = {};
}

void TrajectoryGraph::setTime(double time) {
  query_->time = time;
}

VectorXd TrajectoryGraph::state(int node) const {
  return problem_->value(node);
}

namespace {
// The states of densePath(): Lambda and Psi depend only on tau and dt, so they are built once per
// call for the per_edge interpolation times instead of once per interpolated state.
template <int D>
void appendDensePath(const solver::Problem& problem, const GraphPath& path, int per_edge, double dt,
                     std::vector<VectorXd>& out, std::vector<double>* times) {
  std::vector<gp::GpInterpolator<D>> gains;
  gains.reserve(static_cast<std::size_t>(per_edge));
  for (int k = 1; k <= per_edge; ++k) gains.emplace_back(k * dt / (per_edge + 1), dt);
  for (std::size_t i = 0; i + 1 < path.nodes.size(); ++i) {
    const gp::State<D> xi = problem.value(path.nodes[i]);
    const gp::State<D> xj = problem.value(path.nodes[i + 1]);
    out.emplace_back(xi);
    if (times) times->push_back(i * dt);
    for (const auto& g : gains) {
      out.emplace_back(g.interpolate(xi, xj));
      if (times) times->push_back(i * dt + g.tau());
    }
  }
  out.emplace_back(problem.value(path.nodes.back()));
  if (times) times->push_back((path.nodes.size() - 1) * dt);
}
}  // namespace

std::vector<VectorXd> TrajectoryGraph::densePath(const GraphPath& path, int per_edge,
                                                 std::vector<double>* times) const {
  std::vector<VectorXd> out;
  if (times) times->clear();
  if (path.nodes.empty()) return out;
  const std::size_t count = (path.nodes.size() - 1) * static_cast<std::size_t>(per_edge + 1) + 1;
  out.reserve(count);
  if (times) times->reserve(count);
  forDimension(dim_, [&](auto d) {
    appendDensePath<decltype(d)::value>(*problem_, path, per_edge, settings_.dt, out, times);
  });
  return out;
}

}  // namespace posh::graph
