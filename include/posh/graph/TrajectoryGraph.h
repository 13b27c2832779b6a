#pragma once
/// @file
/// The optimisable trajectory graph behind POSH, GPMP2 and GPMP-GRAPH (docs/design.md §4): a
/// ChainGraph whose nodes are GP support states [p; v] and whose factors are the start/goal
/// priors, an obstacle hinge, a workspace-bounds hinge and a speed hinge on every node, and on
/// every edge a GP prior (Qc scaled by Q_I on cross edges) plus interpolated obstacle hinges. It
/// optimises with sparse LM, extracts the best path, and performs the online step (re-root + prune
/// + re-attach the start prior, warm start).
///
/// Knows nothing of OMPL or scenes: distances come from a distance::DistanceSource. Not
/// thread-safe: one thread per graph (and per DistanceSource).

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <vector>

#include "posh/distance/DistanceSource.h"
#include "posh/factors/ObstacleFactors.h"
#include "posh/graph/ChainGraph.h"
#include "posh/solver/LevenbergMarquardt.h"
#include "posh/solver/Problem.h"

namespace posh::graph {

/// N when neither the planner parameter nor a scene gives one (TrajectoryGraphSettings'
/// default, resolveGraphSettings' fallback).
inline constexpr int kFallbackSupportStates = 20;
/// Start-to-goal time [s] when neither the planner parameter nor a scene gives one.
inline constexpr double kFallbackTotalTime = 10.0;

/// Where the speed hinge on every support state starts, as a fraction of max_speed; the
/// space-time seeds move no faster, so the optimisation does not start them against it.
inline constexpr double kSpeedHingeFraction = 0.9;

/// Every setting of the graph planners, with the defaults the planners document. N_I, R_I, Q_I,
/// ellipse_ratio and keep_classes were tuned together on seeds 1000-1039 of the forest, passage
/// and crossing families (docs/benchmarks.md, "Settings for every family"); config/bench.yaml
/// holds the same values (a test compares them).
struct TrajectoryGraphSettings {
  int chains = 6;                   ///< N_I; 1 gives GPMP2
  double interconnect_ratio = 0.5;  ///< R_I in [0, 1]
  /// Q_I: Qc scale of cross-edge GP priors (> 0). Large values keep chains that went around an
  /// obstacle on different sides from being pulled together by the cross edges.
  double interconnect_noise = 100.0;
  int support_states = kFallbackSupportStates;  ///< N: time steps (N + 1 states per chain)
  double dt = kFallbackTotalTime / kFallbackSupportStates;  ///< between support states [s]
  int check_inter = 5;           ///< interpolated obstacle points per edge
  double qc = 1.0;               ///< GP acceleration PSD, Qc = qc * I [m^2 s^-3]
  double obstacle_sigma = 0.1;   ///< sigma_obs [m]
  double safety_distance = 0.5;  ///< eps [m]
  double robot_radius = 0.5;     ///< r [m]
  double fix_sigma = 1e-4;       ///< start prior std dev
  double goal_sigma = 1e-4;      ///< goal prior std dev
  /// Largest minor radius of the initial half-ellipses, as a fraction of half the start-goal
  /// distance; chains get radii evenly spread in [-ratio, ratio] (N_I = 1: the straight line).
  double ellipse_ratio = 0.4;
  /// Factors query the obstacles at their own time (root time + time offset) instead of the
  /// root's (the paper). The planners set it for prediction = constant_velocity or oracle; what
  /// the source returns at a future time (prediction or truth) is the source's business.
  bool time_aware = false;
  /// Prediction uncertainty (factors::ObstacleQuery::growth): a hinge point s seconds after the
  /// root wants safety_distance + min(prediction_growth * s, prediction_growth_cap) of
  /// clearance [m/s, m]. 0: the constant margin of the paper.
  double prediction_growth = 0.0;
  double prediction_growth_cap = 1.0;
  /// Hysteresis on the best path's homotopy class (updateBestPath): after a commit, a best path
  /// in another class than the last one's remainder replaces it only when its cost is below
  /// (1 - switch_margin) times the remainder's, or the remainder became infeasible while it is
  /// feasible. 0: always the cheapest path (the paper). The default 0.1, with fallback = evade
  /// (docs/benchmarks.md, "Fallback and class hysteresis"), halved POSH's homotopy switches per
  /// episode at equal or better success on the families and recordings it was tuned on.
  double switch_margin = 0.1;
  /// Fastest the robot can move [m/s]; 0 = unlimited. Every support state gets a speed hinge
  /// (SpeedLimitFactor from 0.9 max_speed on, sigma = obstacle_sigma / dt), and an edge whose mean
  /// speed (support-state displacement / dt) exceeds it is infeasible: a robot cannot follow it,
  /// typically a cross edge between chains metres apart, which a weak cross prior (large Q_I) makes
  /// cheap.
  double max_speed = 0.0;
  int max_obstacles = 1;  ///< most obstacles one distance query can return
  /// Workspace box [m]; a state outside it makes its edge infeasible (z ignored in 2D).
  Eigen::Vector3d lower = Eigen::Vector3d::Constant(-1e300);
  Eigen::Vector3d upper = Eigen::Vector3d::Constant(1e300);
  solver::LevenbergMarquardtOptions lm;  ///< should_stop is set per optimize() call
  /// LM relative tolerance of every optimisation after the first since build(): the replans,
  /// warm-started at the last optimum (lm.relative_tolerance is the first solve's). What a
  /// replan leaves of its slow tail the next one starts from, so the online loop keeps
  /// converging; measured on the forest benchmark (520 episodes), 1e-4 instead of 1e-5 left
  /// every planner's success rate within 1.4 points and cut the replan's LM iterations from 19
  /// to 11 (docs/performance.md).
  double replan_relative_tolerance = 1e-4;
  /// Online class keeping (POSH in 2D, graph::ClassKeeper): after a committed step, when the
  /// chains' root-to-goal paths fall into fewer than N_I homotopy classes, grow chains from the
  /// root in missing classes. Off: the paper, whose graph thins out as it is pruned.
  bool keep_classes = true;
  /// Class keeping: after an attempt that left fewer than N_I classes, the next attempt waits
  /// this many committed steps unless the class count drops meanwhile.
  int regrow_period = 4;
  /// A replan's LM starts at the damping the last optimisation converged with (capped at 1)
  /// instead of lm.lambda_initial. Off: on the families (seeds 100-119) it cut the replans'
  /// iterations but lowered success (docs/performance.md, "Replan damping").
  bool warm_damping = false;
};

/// The initial shape of chain `chain` of `chains` from start to goal over `total_time` [s]: a
/// half-ellipse of minor radius ellipse_ratio * (half the start-goal distance), spread evenly in
/// [-ratio, ratio] over the chains, traversed with a smoothstep profile (at rest at both ends);
/// one chain: the straight line at constant velocity. The graph's ellipse initialisation, and
/// the guide a space-time seed follows.
class InitialShape {
 public:
  InitialShape(const Eigen::VectorXd& start, const Eigen::VectorXd& goal, int chain, int chains,
               double ellipse_ratio, double total_time);
  /// Position and velocity [m, m/s] at time fraction s in [0, 1].
  void at(double s, Eigen::VectorXd& p, Eigen::VectorXd& v) const;
  /// Positions at layers 0 .. layers (equal time steps).
  std::vector<Eigen::VectorXd> positions(int layers) const;

 private:
  Eigen::VectorXd p0_, axis_, u_, normal_;
  double half_ = 0, b_ = 0, total_ = 1;
  bool straight_ = false;
};

/// How TrajectoryGraph::build reads seeds: polylines resampled at equal arc length over the
/// layers, or one position per layer as given (a timed trajectory, e.g. a space-time search's).
enum class SeedTiming { ArcLength, PerLayer };

class TrajectoryGraph {
 public:
  /// @param dimension workspace dimension, 2 or 3. @param source outlives the graph.
  /// @throws std::invalid_argument for invalid settings.
  TrajectoryGraph(TrajectoryGraphSettings settings, int dimension,
                  const distance::DistanceSource* source);
  ~TrajectoryGraph();

  /// Builds the graph from scratch. start_state is [p; v] (2D entries), goal a position (D).
  /// `time` is the scene time the obstacles are read at [s]. `seeds`, if given, replace the
  /// ellipse initialisation of the first seeds->size() chains: one polyline of positions per
  /// chain, resampled to the layers (SeedTiming::ArcLength) or one position per layer, N + 1 of
  /// them (SeedTiming::PerLayer; velocities are central differences). `goal_velocity` (D
  /// entries; empty: at rest) is the velocity the goal prior asks for: a receding horizon's
  /// window end is passed, not stopped at.
  /// `should_stop`, if set, is polled while the factors are made (a large graph takes
  /// milliseconds); when it returns true the build is abandoned and the graph is left unbuilt.
  /// @return false if it was cancelled.
  bool build(const Eigen::VectorXd& start_state, const Eigen::VectorXd& goal, double time,
             const std::vector<std::vector<Eigen::VectorXd>>* seeds = nullptr,
             const std::function<bool()>& should_stop = {},
             SeedTiming timing = SeedTiming::ArcLength,
             const Eigen::VectorXd& goal_velocity = Eigen::VectorXd());
  bool built() const { return topology_ != nullptr; }

  /// Optimises the whole graph from its current values (warm start). should_stop is checked
  /// between LM iterations. The first call after build() stops at lm.relative_tolerance, later
  /// ones at replan_relative_tolerance.
  solver::LevenbergMarquardtSummary optimize(const std::function<bool()>& should_stop = {});

  /// Evaluates every edge's cost and feasibility at the current values and returns the optimal
  /// path (feasible paths preferred). An edge is feasible when its end node and interpolated
  /// points are collision-free and in bounds and it is no faster than max_speed. Also stored as
  /// best().
  const GraphPath& updateBestPath();
  /// The same, polling `should_stop` every 8 nodes / edges (each costs distance queries);
  /// nullptr when it returned true: best() is then unchanged and some edgeCost() values are
  /// from the current values, others from before.
  const GraphPath* updateBestPath(const std::function<bool()>& should_stop);
  const GraphPath& best() const { return best_; }
  /// The last updateBestPath() kept the committed path's class over a cheaper path in another
  /// class (hysteresis).
  bool lastSwitchHeld() const { return switch_held_; }
  /// Whether the committed path's remainder (the incumbent of the class hysteresis) runs along
  /// `chain`: class keeping keeps such a chain, or the hysteresis would lose what it holds.
  bool incumbentUses(int chain) const;

  /// Online step: the next node of best() becomes the root at `measured_state` ([p; v]); the
  /// unreachable part is pruned; obstacle factors now read the scene at `time` [s].
  /// @throws std::logic_error if there is no best path or the root is already the goal.
  void commit(const Eigen::VectorXd& measured_state, double time);

  /// Keeps only best() (GPMP-GRAPH after its first solve). @throws std::logic_error without one.
  void collapseToBest();

  /// Grows a chain from the root to the goal (class keeping, ChainGraph::addChain) with the
  /// factors of the originals: obstacle and bounds hinges on its nodes, a GP prior and
  /// interpolated obstacle hinges on its edges (Q_I-scaled priors on the cross edges to
  /// `neighbours`). `layer_positions` are its initial positions, one per layer from the root's
  /// to the goal's (N - root layer + 1 entries; the first and last only shape the initial
  /// velocities, which are central differences). Changes the problem's structure, so the next
  /// optimize() rebuilds the solver's pattern and analysis. best() is cleared.
  /// @throws std::invalid_argument for a wrong number or size of positions.
  ChainGraph::Added addChain(const std::vector<Eigen::VectorXd>& layer_positions,
                             const std::vector<int>& neighbours);
  /// Receding horizon (docs/design.md §4.2): one more layer at the far end
  /// (ChainGraph::extendGoal) with the factors of the originals; the new layer's nodes start at
  /// the old goal's state, the goal moves to `goal` with `goal_velocity` (its prior too), one
  /// layer later. Changes the problem's structure (the next optimize() rebuilds the pattern);
  /// best() is cleared. @throws std::logic_error before build() or at the goal,
  /// std::invalid_argument for a goal of the wrong size or more than kMaxSupportStates layers.
  void extendGoal(const Eigen::VectorXd& goal, const Eigen::VectorXd& goal_velocity);
  /// Removes a chain (class keeping makes room with it) and what becomes unreachable, with their
  /// factors (ChainGraph::removeChain). best() is cleared.
  void removeChain(int chain);

  /// The obstacles (2D) that can tell this graph's paths' homotopy classes apart: those whose
  /// reference point lies in the box of the alive nodes widened by half the root-goal distance
  /// (where chains grown from the root run). Two paths with the same ends are homotopic unless
  /// an obstacle lies inside the loop they make, which is inside their box, so the others change
  /// no comparison; dropping them keeps class bookkeeping independent of the route's length.
  /// False when the source knows no obstacle discs.
  bool classObstacles(std::vector<distance::ObstacleDisc>& out) const;

  /// Retargets the obstacle factors to read the scene at `time` [s] (no structural change).
  void setTime(double time);
  double time() const { return query_->time; }

  const ChainGraph& topology() const { return *topology_; }
  const solver::Problem& problem() const { return *problem_; }
  const TrajectoryGraphSettings& settings() const { return settings_; }
  const distance::DistanceSource& source() const { return *query_->source; }
  int dimension() const { return dim_; }
  /// Layer of the current root (the number of committed steps).
  int rootLayer() const { return topology_->node(topology_->root()).layer; }
  bool atGoal() const { return built() && topology_->root() == topology_->goal(); }

  /// State [p; v] of a node at the current values.
  Eigen::VectorXd state(int node) const;
  double edgeCost(int edge) const { return edge_cost_[edge]; }
  bool edgeFeasible(int edge) const { return edge_feasible_[edge] != 0; }
  /// Clear of static obstacles and in bounds at the last updateBestPath() (implied by
  /// edgeFeasible; graph::bestPath's second admission).
  bool edgeClearOfStatic(int edge) const { return edge_clear_of_static_[edge] != 0; }

  /// States along a path: every support state plus `per_edge` GP-interpolated states between
  /// consecutive ones. Times (seconds after the root) go to `times` if given.
  std::vector<Eigen::VectorXd> densePath(const GraphPath& path, int per_edge,
                                         std::vector<double>* times = nullptr) const;

  /// Total cost 0.5 sum ||e||^2 of the problem at the current values.
  double totalCost() const { return problem_->cost(); }

 private:
  struct EdgeFactors {
    solver::FactorId gp = solver::kInvalidFactorId;
    std::shared_ptr<const solver::Factor> gp_factor;  // the same factor, for updateBestPath()
    std::vector<solver::FactorId> interpolated;
  };
  struct NodeFactors {
    solver::FactorId obstacle = solver::kInvalidFactorId;
    solver::FactorId prior = solver::kInvalidFactorId;   // start or goal prior
    solver::FactorId bounds = solver::kInvalidFactorId;  // workspace box hinge
    solver::FactorId speed = solver::kInvalidFactorId;   // max_speed hinge on the velocity
  };

  void addNodeFactors(int node);
  void addEdgeFactors(int edge);
  void refreshTimeOffsets();
  /// Time-aware factors: tells the distance source every time they will query (each layer and
  /// interpolation point from the root on), so it poses the obstacles once per time.
  void prepareQueryTimes();
  double factorCost(solver::FactorId id) const;
  // 0.5 ||e||^2 of `factor` at the given variable values (as in its evaluate()).
  double factorCost(const solver::Factor& factor, const double* const* x) const;
  bool inBounds(const Eigen::Vector3d& p) const;
  /// Lower bound on the clearance beyond the robot radius of `p` from the static obstacles
  /// (DistanceSource::isStatic), from one query with `cutoff` [m]: -1 outside the workspace,
  /// +inf when the source has no static obstacles.
  double staticClearance(const Eigen::Vector3d& p, double cutoff) const;
  /// Whether the straight piece p-q keeps the robot clear of the static obstacles, given the
  /// two ends' staticClearance(); halves the piece up to four times where the ends' balls do
  /// not meet. Conservative: true is proven, false may be a tight but free gap.
  bool staticClearPiece(const Eigen::Vector3d& p, double p_clearance, const Eigen::Vector3d& q,
                        double q_clearance, int depth = 0) const;
  /// The edge between support states `from` and `to` (their values) is at most max_speed fast.
  bool withinSpeed(const double* from, const double* to) const;
  void initialValues(const Eigen::VectorXd& start_state, const Eigen::VectorXd& goal,
                     const std::vector<std::vector<Eigen::VectorXd>>* seeds, SeedTiming timing,
                     const Eigen::VectorXd& goal_velocity,
                     std::vector<Eigen::VectorXd>& values) const;
  void applyRemoval(const ChainGraph::Removed& removed);
  /// The per-node and per-edge arrays sized to the topology after it grew (addChain,
  /// extendGoal); new entries empty.
  void growPerElementArrays();
  /// Hysteresis: the remainder of the committed path (incumbent_) if it is still alive, in
  /// another class than `candidate` and not beaten by switch_margin; else `candidate`.
  GraphPath holdClass(GraphPath candidate);
  /// The axis-aligned box of the alive nodes' positions [m] (z = 0 in 2D).
  void aliveBox(Eigen::Vector3d& lo, Eigen::Vector3d& hi) const;
  /// The path's support positions (x, y) followed by the goal, for its h-signature.
  void pathPlanar(const GraphPath& path, std::vector<Eigen::Vector2d>& out) const;

  TrajectoryGraphSettings settings_;
  int dim_;
  std::shared_ptr<factors::ObstacleQuery> query_;
  // The check_inter interpolation points of an edge, shared by every edge (one set per
  // dimension; only the graph's own is filled).
  std::vector<std::shared_ptr<const gp::GpInterpolator<2>>> interpolators2_;
  std::vector<std::shared_ptr<const gp::GpInterpolator<3>>> interpolators3_;
  template <int D>
  std::vector<std::shared_ptr<const gp::GpInterpolator<D>>>& interpolatorsOf() {
    if constexpr (D == 2)
      return interpolators2_;
    else
      return interpolators3_;
  }
  // The GP priors of chain edges and of cross edges (noise scaled by Q_I), keys 0 -> 1: every
  // edge's prior copies one of them instead of recomputing Q(dt)^-1 and its square root.
  std::shared_ptr<const solver::Factor> gp_chain_prototype_;
  std::shared_ptr<const solver::Factor> gp_cross_prototype_;
  std::unique_ptr<ChainGraph> topology_;
  std::unique_ptr<solver::Problem> problem_;
  std::unique_ptr<solver::LevenbergMarquardt> lm_;
  std::vector<NodeFactors> node_factors_;
  std::vector<EdgeFactors> edge_factors_;
  // Obstacle factors by node / (edge, k), kept to retarget their time offsets after a step.
  std::vector<std::shared_ptr<factors::ObstacleFactorBase>> node_obstacle_;
  std::vector<std::vector<std::shared_ptr<factors::ObstacleFactorBase>>> edge_obstacle_;
  std::vector<double> edge_cost_;
  std::vector<char> edge_feasible_;
  std::vector<char> edge_clear_of_static_;  // bestPath()'s second admission
  GraphPath best_;
  // The committed best path from the new root on (commit()), for the class hysteresis; empty
  // when there is none or hysteresis is off.
  GraphPath incumbent_;
  bool switch_held_ = false;
  std::vector<distance::ObstacleDisc> discs_;      // scratch of holdClass()
  std::vector<Eigen::Vector2d> centres_, planar_;  // scratch of holdClass()
  // Scratch for cost evaluation (sized once per build).
  mutable std::vector<double> error_scratch_;
  // updateBestPath(): each node's obstacle-hinge cost and collision check, reused by every edge
  // into it (kept as members so repeated calls do not allocate).
  std::vector<double> node_hinge_cost_;
  std::vector<char> node_feasible_;
  std::vector<double> node_static_clearance_;  // beyond the robot radius [m], a lower bound
  std::vector<Eigen::Vector3d> node_point_;    // z = 0 in 2D
  mutable std::vector<distance::ObstacleDistance> static_hits_;  // staticClearance() scratch
  std::vector<const double*> node_values_;  // each alive node's values (one slot lookup each)
  // Pruned nodes whose variables are still in the problem, without factors: removing only the
  // factors keeps every slot, so the solver keeps its pattern and symbolic analysis. They are
  // removed for real once they are a quarter of the variables (kRetiredFraction).
  std::vector<solver::Key> retired_;
  std::vector<double> query_times_;  // scratch of prepareQueryTimes()
  bool optimized_ = false;           // optimize() ran since build(): the next one is a warm replan
  double warm_lambda_ = 0.0;         // lambda the last optimize() converged with (0: it did not)
};

}  // namespace posh::graph
