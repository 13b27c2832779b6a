#pragma once
/// @file
/// POSH, GPMP2 and GPMPGraph as OMPL geometric planners: thin adapters over
/// graph::TrajectoryGraph (docs/design.md §4). One code path, three behaviours:
///  - POSH: the graph of N_I chains is kept; each online step prunes and re-optimises it.
///  - GPMP2: one chain (straight-line initialisation), re-optimised every step.
///  - GPMPGraph: the full graph at the first solve, then only its best path, as GPMP2.
///
/// Online replanning through the OMPL interface: after the app advances the DynamicScene, it
/// replaces the ProblemDefinition's start with the measured state and calls solve() again; the
/// planner then commits the step (re-root at the next node of its last best path, prune, warm
/// start) instead of rebuilding. commitStep() does the same explicitly with a full [p; v] state.
/// clear() forgets the graph, so the next solve() builds afresh.
///
/// Distances: with a posh::ompl_bridge::SceneValidityChecker, exact FCL distances and gradients at
/// the scene's time; with another checker that provides clearance(), that clearance with
/// finite-difference gradients; with an isValid-only checker, a signed distance field sampled
/// from isValid on a grid over the bounds (built in setup()).
///
/// What solve() reports follows OMPL's conventions, whatever the checker:
///  - EXACT_SOLUTION only for a path that the space information itself accepts: every state
///    inside the bounds, PathGeometric::check() and si->checkMotion() segment by segment. When
///    the optimised plan fails that check, one chain seeded with it is re-optimised with denser
///    obstacle checks and a growing safety margin while the termination condition allows.
///  - APPROXIMATE_SOLUTION: the longest valid prefix of the best plan (clamped to the bounds),
///    so a valid path that stops short; the solution difference is the distance from its end to
///    the goal. The full plan stays available through lastPathStates().
///  - The first state is a copy of the start state, the last of an exact path a copy of the
///    goal state; costs (intermediate-solution callback, progress property "best cost",
///    PlannerData) are in the problem's optimisation objective (path length without one).
///  - The termination condition is polled from the start of solve(), during graph construction
///    and before the first linearisation and symbolic analysis of the solver.

#include <Eigen/Core>
#include <limits>
#include <memory>
#include <string>

#include <ompl/base/OptimizationObjective.h>
#include <ompl/base/Planner.h>
#include <ompl/geometric/PathGeometric.h>

#include "posh/graph/ClassKeeper.h"
#include "posh/graph/PlannerParameters.h"
#include "posh/graph/TrajectoryGraph.h"

namespace posh::planners {

enum class GraphPlannerMode { POSH, GPMP2, GPMPGraph };

/// What the obstacle factors know of the obstacles' future (parameter `prediction`).
///  - None (the paper): every factor reads the obstacles at the current time.
///  - ConstantVelocity: a factor at time offset s after the root reads each obstacle
///    extrapolated from its pose and velocity at the current time only (what a robot can know).
///  - Oracle: the true future poses. No robot has them; it exists as the ceiling of the
///    benchmark tables.
/// Only for our own scene checker (SceneValidityChecker); other checkers know no time, so every
/// mode reads them as they are.
enum class Prediction { None, ConstantVelocity, Oracle };
/// "none", "constant_velocity", "oracle".
const char* toString(Prediction p);
/// @throws std::invalid_argument naming the valid values.
Prediction parsePrediction(const std::string& name);

class GraphPlanner : public ompl::base::Planner {
 public:
  GraphPlanner(const ompl::base::SpaceInformationPtr& si, GraphPlannerMode mode);
  ~GraphPlanner() override;

  using ompl::base::Planner::solve;  // keep solve(seconds) visible
  ompl::base::PlannerStatus solve(const ompl::base::PlannerTerminationCondition& ptc) override;
  void clear() override;
  void setup() override;
  void getPlannerData(ompl::base::PlannerData& data) const override;

  GraphPlannerMode mode() const { return mode_; }

  /// Online step with a full measured state [p; v] (2 * dimension entries): commits the step to
  /// the next node of the last best path. The next solve() re-optimises the pruned graph.
  /// @throws std::logic_error if there is no graph or no best path yet.
  void commitStep(const Eigen::VectorXd& measured_state);

  /// The online step's target: the planned state [p; v] (2 * dimension entries) `t` seconds
  /// after the root along the last best path, i.e. the first state of lastPathStates() at or
  /// after t (1e-9 s tolerance), the last one when t is past the end. The support states lie
  /// every dt, so at t = dt this is the next support state, the one commitStep() re-roots at.
  /// @throws std::logic_error before the first solve that produced a path.
  Eigen::VectorXd plannedStateAt(double t) const;

  /// Where the graph reads distances (nullptr before setup()): with our scene checker a
  /// SceneDistance over true or predicted poses, as `prediction` says.
  const distance::DistanceSource* distanceSource() const;
  /// The graph after the last solve (nullptr before the first).
  const graph::TrajectoryGraph* trajectoryGraph() const { return graph_.get(); }
  /// Homotopy classes of the graph's chains at the last build or commit, and the chains class
  /// keeping grew there (graph::ClassKeeper; classes -1 in 3D or without obstacle discs).
  const graph::ClassStats& classStats() const { return class_keeper_.stats(); }
  /// Summary of the last LM solve.
  const solver::LevenbergMarquardtSummary& lastSummary() const { return last_summary_; }
  /// The full best plan of the last solve: dense states [p; v] of the graph's best path and
  /// their times after the root [s]. Unlike the OMPL solution path, this is the whole plan to
  /// the goal even when it is not valid (an approximate answer's path stops short), with
  /// velocities: what an online loop executes.
  const std::vector<Eigen::VectorXd>& lastPathStates() const { return last_states_; }
  const std::vector<double>& lastPathTimes() const { return last_times_; }
  bool lastPathFeasible() const { return last_feasible_; }

  // ---- parameters: the table in posh/graph/PlannerParameters.h is their single source (names,
  // ranges, defaults, descriptions). Each is declared to OMPL (params().setParam works; a
  // rejected value is logged by OMPL with its reason and setParam returns false). The typed
  // setters throw std::invalid_argument with the reason. -------------------------------------

  /// Sets a declared parameter from text, strictly parsed and range-checked.
  /// @return "" on success, else the reason (naming the parameter and its range); nothing
  /// changes then.
  std::string setParameter(const std::string& name, const std::string& value);
  /// The current value as text ("" for a parameter this planner does not declare).
  std::string getParameter(const std::string& name) const;
  /// Every parameter's current value.
  const graph::PlannerSettings& settings() const { return params_; }

  void setChains(int n);
  int getChains() const { return params_.graph.chains; }
  void setInterconnectRatio(double r);
  double getInterconnectRatio() const { return params_.graph.interconnect_ratio; }
  void setInterconnectNoise(double q);
  double getInterconnectNoise() const { return params_.graph.interconnect_noise; }
  /// N time steps; 0 = take the scene's horizon (dt, layers) when the checker has a scene.
  void setSupportStates(int n);
  int getSupportStates() const { return params_.support_states; }
  /// Total time from start to goal [s]; 0 = the scene's horizon duration (or 10 s).
  void setTotalTime(double t);
  double getTotalTime() const { return params_.total_time; }
  void setCheckInter(int k);
  int getCheckInter() const { return params_.graph.check_inter; }
  void setQc(double qc);
  double getQc() const { return params_.graph.qc; }
  void setObstacleSigma(double s);
  double getObstacleSigma() const { return params_.graph.obstacle_sigma; }
  void setSafetyDistance(double e);
  double getSafetyDistance() const { return params_.graph.safety_distance; }
  void setEllipseRatio(double r);
  double getEllipseRatio() const { return params_.graph.ellipse_ratio; }
  void setLmMaxIterations(int n);
  int getLmMaxIterations() const { return params_.graph.lm.max_iterations; }
  void setLmRelativeTolerance(double tol);
  double getLmRelativeTolerance() const { return params_.graph.lm.relative_tolerance; }
  void setLmReplanRelativeTolerance(double tol);
  double getLmReplanRelativeTolerance() const { return params_.graph.replan_relative_tolerance; }
  void setLmLambdaInitial(double l);
  double getLmLambdaInitial() const { return params_.graph.lm.lambda_initial; }
  void setLinearSolver(const std::string& name);
  std::string getLinearSolver() const { return params_.graph.lm.linear_solver; }
  /// "none" | "constant_velocity" | "oracle" (see Prediction); takes effect at the next graph
  /// build. The former boolean `time_aware` is rejected with a pointer here (time_aware=1 was
  /// constant_velocity).
  void setPrediction(const std::string& name);
  std::string getPrediction() const { return toString(prediction()); }
  Prediction prediction() const { return static_cast<Prediction>(params_.prediction); }
  /// Grid cell [m] of the distance field built from an isValid-only checker; 0 = auto
  /// (1/256 of the largest bound extent in 2D, 1/64 in 3D).
  void setSdfResolution(double cell);
  double getSdfResolution() const { return params_.sdf_resolution; }
  /// Chain seeding: "" (default) = half-ellipses; the name of an OMPL planner (e.g.
  /// "RRTConnect") = one path of that planner per chain; "sampler" = one via-point per chain
  /// from the space's valid-state sampler. Seeds are resampled to the layers.
  void setSeedPlanner(const std::string& name);
  std::string getSeedPlanner() const { return params_.seed_planner; }
  /// Time for each seeding planner run [s].
  void setSeedTime(double seconds);
  double getSeedTime() const { return params_.seed_time; }
  /// Interpolated states per edge in the returned path.
  void setPathDensity(int k);
  int getPathDensity() const { return params_.path_density; }

 private:
  struct Context;  // distance source and scene access, made in setup()
  /// `online`: a step of a running episode, where an invalid start is accepted.
  bool readStartAndGoal(Eigen::VectorXd& start, Eigen::VectorXd& goal,
                        ompl::base::PlannerStatus& status, bool online);
  ompl::base::PlannerStatus optimizeAndReport(const ompl::base::PlannerTerminationCondition& ptc,
                                              const Eigen::VectorXd& goal, bool online);
  /// The dense plan as an OMPL path: states clamped to the bounds, the first a copy of the
  /// start state, the last a copy of the goal state.
  std::shared_ptr<ompl::geometric::PathGeometric> toOmplPath(
      const std::vector<Eigen::VectorXd>& states) const;
  /// Returns true when the space information accepts all of `path` (states in bounds and
  /// valid, its motion validator per segment: si->checkMotion, or with our
  /// SceneMotionValidator its polyline check validSegments(), which accepts only segments
  /// checkMotion accepts); `prefix` is then unspecified (the path is its own prefix). Otherwise
  /// copies into `prefix` the longest accepted prefix (the last valid point of the failing
  /// segment included) and returns false; also false when `ptc` is given and fires.
  bool validPrefix(const ompl::geometric::PathGeometric& path,
                   ompl::geometric::PathGeometric& prefix,
                   const ompl::base::PlannerTerminationCondition* ptc) const;
  /// Re-optimises one chain seeded with `best` with denser checks and a larger margin until
  /// its path is valid; nullptr when the condition fires first or the rounds run out.
  std::shared_ptr<ompl::geometric::PathGeometric> refine(
      const graph::GraphPath& best, const Eigen::VectorXd& goal,
      const ompl::base::PlannerTerminationCondition& ptc) const;
  ompl::base::OptimizationObjectivePtr objective() const;
  double sceneTime() const;
  /// Chain seeds from the seed_planner parameter (empty when none or when seeding found nothing).
  std::vector<std::vector<Eigen::VectorXd>> seedChains(
      const Eigen::VectorXd& start, const Eigen::VectorXd& goal, int chains,
      const ompl::base::PlannerTerminationCondition& ptc);
  void declareParameters();
  /// The row of `name` if this planner declares it, else nullptr.
  const graph::ParameterSpec* parameterSpec(const std::string& name) const;
  /// "" or why `name` cannot seed the chains (needs the planner registry, so not in the table).
  static std::string checkSeedPlanner(const std::string& name);

  void makeSceneDistance(Context& ctx) const;

  GraphPlannerMode mode_;
  graph::PlannerSettings params_;
  std::unique_ptr<Context> context_;
  std::unique_ptr<graph::TrajectoryGraph> graph_;
  graph::ClassKeeper class_keeper_;  // counts classes every step; regrows them (POSH only)
  Eigen::VectorXd last_start_;       // start position the graph's root was given
  solver::LevenbergMarquardtSummary last_summary_;
  std::vector<Eigen::VectorXd> last_states_;
  std::vector<double> last_times_;
  bool last_feasible_ = false;
  // The start (owned by the ProblemDefinition) and goal states of the current solve.
  const ompl::base::State* start_state_ = nullptr;
  ompl::base::State* goal_state_ = nullptr;
  double last_cost_ = std::numeric_limits<double>::infinity();  // reported path, objective
  bool collapsed_ = false;  // GPMPGraph: reduced to one chain already
  int total_iterations_ = 0;
};

/// The paper's planner.
class POSH : public GraphPlanner {
 public:
  explicit POSH(const ompl::base::SpaceInformationPtr& si)
      : GraphPlanner(si, GraphPlannerMode::POSH) {}
};

/// GPMP2 (Mukadam et al.): one chain.
class GPMP2 : public GraphPlanner {
 public:
  explicit GPMP2(const ompl::base::SpaceInformationPtr& si)
      : GraphPlanner(si, GraphPlannerMode::GPMP2) {}
};

/// GPMP-GRAPH (Huang et al.) as the paper runs it online: full graph once, then its best chain.
class GPMPGraph : public GraphPlanner {
 public:
  explicit GPMPGraph(const ompl::base::SpaceInformationPtr& si)
      : GraphPlanner(si, GraphPlannerMode::GPMPGraph) {}
};

}  // namespace posh::planners
