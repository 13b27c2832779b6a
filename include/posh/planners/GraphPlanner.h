#pragma once
/// @file
/// The shared OMPL face of the graph planners (docs/design.md §4): `GraphPlanner` is the base of
/// POSH, GPMP2 and GPMPGraph (posh/planners/POSH.h, GPMP2.h, GPMPGraph.h), a thin adapter over
/// graph::TrajectoryGraph. What differs between the planners is in their own classes: their
/// features (graph::GraphPlannerKind: which parameters they declare, their default chains) and
/// the hooks afterBestPath() (GPMPGraph keeps only its first best path) and afterCommit()
/// (POSH grows chains in lost homotopy classes).
///
/// What a solve() does is decided by the problem, not guessed:
///  - The first solve, and any solve after the problem definition, its goal or its start
///    changed (setProblemDefinition, setGoalState, a new start state), or after the plan reached
///    the goal, builds the graph afresh for the current start and goal. A GoalRegion is sampled
///    once per problem and goal object.
///  - Online replanning is explicit: commitStep(measured) re-roots the graph at the next node of
///    the last best path (prune, warm start); the app then puts the same position as the
///    ProblemDefinition's start and calls solve(), which re-optimises the stepped graph.
///  - Another solve() with nothing changed re-optimises the graph where it is.
/// clear() forgets the graph.
///
/// Distances: with a posh::ompl_bridge::SceneValidityChecker, exact FCL distances and gradients at
/// the scene's time; with a posh::ompl_bridge::TimedValidityChecker (an app's own moving world),
/// its clearance or validity at the factors' own times; with another checker that provides
/// clearance(), that clearance with finite-difference gradients; with an isValid-only checker, a
/// signed distance field sampled from isValid on a grid over the bounds, resampled at every
/// solve() (the app's world may have changed).
///
/// What solve() reports follows OMPL's conventions, whatever the checker:
///  - EXACT_SOLUTION only for a path that the space information itself accepts: every state
///    inside the bounds, PathGeometric::check() and si->checkMotion() segment by segment (with a
///    time-aware checker or our motion validator, each segment at the times the robot traverses
///    it). When the optimised plan fails that check, one chain seeded with it is re-optimised
///    with denser obstacle checks and a growing safety margin while the termination condition
///    allows.
///  - APPROXIMATE_SOLUTION: the longest valid prefix of the best plan (clamped to the bounds),
///    so a valid path that stops short; the solution difference is the distance from its end to
///    the goal. The full plan stays available through lastPathStates(). When the plan was made
///    against predicted motion and only the check against the checker's world rejects it,
///    lastCheck() and a log line say so.
///  - The first state is a copy of the start state, the last of an exact path a copy of the
///    goal state; costs (intermediate-solution callback, progress property "best cost",
///    PlannerData) are in the problem's optimisation objective (path length without one).
///  - ABORT when setup() failed (setupError() says why), INVALID_START / INVALID_GOAL /
///    UNRECOGNIZED_GOAL_TYPE for the problem's faults, TIMEOUT when the termination condition
///    fired before any path existed.
///  - The termination condition is polled from the start of solve(), during graph construction
///    and before the first linearisation and symbolic analysis of the solver.

#include <Eigen/Core>
#include <atomic>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <ompl/base/OptimizationObjective.h>
#include <ompl/base/Planner.h>
#include <ompl/geometric/PathGeometric.h>

#include "posh/graph/ClassKeeper.h"
#include "posh/graph/CostToGo.h"
#include "posh/graph/PlannerParameters.h"
#include "posh/graph/SpaceTimeSeeder.h"
#include "posh/graph/TrajectoryGraph.h"
#include "posh/planners/ExplainedPlanner.h"

namespace posh::planners {

/// What the obstacle factors know of the obstacles' future (parameter `prediction`).
///  - None (the paper): every factor reads the obstacles at the current time.
///  - ConstantVelocity: a factor at time offset s after the root reads each obstacle
///    extrapolated from its pose and velocity at the current time only (what a robot can know).
///    With an app's TimedValidityChecker, the factors read the checker at their own times: the
///    app's own prediction.
///  - Oracle: the true future poses. No robot has them; it exists as the ceiling of the
///    benchmark tables.
/// Checkers that know no time (plain OMPL checkers) are read as they are in every mode.
enum class Prediction { None, ConstantVelocity, Oracle };
/// "none", "constant_velocity", "oracle".
const char* toString(Prediction p);
/// @throws std::invalid_argument naming the valid values.
Prediction parsePrediction(const std::string& name);

/// How the last solve's plan fared in the space information's own check (lastCheck()).
struct PlanCheck {
  /// The segments were checked at the times the robot traverses them (a time-aware checker
  /// or our motion validator with a timed plan), not all at the current time.
  bool at_plan_times = false;
  /// The plan was made against predicted obstacle motion (prediction != none on a source
  /// that knows time), so the factors saw a world the check does not.
  bool planned_against_prediction = false;
  bool passed = false;  ///< every state and segment accepted (and the goal reached)
  /// Every state and segment accepted, whether or not the plan reaches the goal (a receding
  /// horizon's plan ends at its window end).
  bool collision_free = false;
  /// When the check failed: the time after the root [s] of the first rejected segment's
  /// start, and why in words (empty when it passed).
  double failed_at = std::numeric_limits<double>::quiet_NaN();
  std::string reason;
};

/// The base of the graph planners POSH, GPMP2 and GPMPGraph (see the file comment).
class GraphPlanner : public ompl::base::Planner, public ExplainedPlanner {
 public:
  ~GraphPlanner() override;

  using ompl::base::Planner::solve;  // keep solve(seconds) visible
  ompl::base::PlannerStatus solve(const ompl::base::PlannerTerminationCondition& ptc) override;
  void clear() override;
  void setup() override;
  void getPlannerData(ompl::base::PlannerData& data) const override;
  /// A new problem definition: the next solve() builds afresh.
  void setProblemDefinition(const ompl::base::ProblemDefinitionPtr& pdef) override;

  /// This planner's name and features (which parameters it declares).
  const graph::GraphPlannerKind& kind() const { return kind_; }
  /// Why the last setup() failed ("" when it succeeded or has not run).
  const std::string& setupError() const override { return setup_error_; }

  /// Declares that solve() is called in an online loop that steps the plan (commitStep), so a
  /// receding horizon's window applies from the first solve. Without it, a solve before the
  /// first commitStep is taken for a one-shot query and plans the whole route (up to four
  /// windows long; docs/design.md §4.2). Kept across clear(): it is how the app uses the
  /// planner, not part of the plan.
  void setOnline(bool online) { online_ = online; }

  /// Online step: re-roots the graph at the next node of the last best path with the robot's
  /// measured state: [p; v] (2 * dimension entries), or the position only (dimension entries),
  /// which keeps that node's planned velocity. The app then puts the same position as the
  /// problem's start; the next solve() re-optimises the pruned graph (an invalid start is
  /// accepted then: the robot is where it is).
  /// @throws std::logic_error if !canCommitStep(); std::invalid_argument for a wrong size.
  void commitStep(const Eigen::VectorXd& measured);
  /// Whether there is a best path to step along (a graph with a best path of two or more
  /// nodes that has not reached the goal).
  bool canCommitStep() const;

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
  /// How the last solve's plan fared in the space information's check.
  const PlanCheck& lastCheck() const { return last_check_; }

  // ---- parameters: the table in posh/graph/PlannerParameters.h is their single source (names,
  // ranges, defaults, descriptions, which planners declare them). Each is declared to OMPL
  // (params().setParam works; a rejected value is logged by OMPL with its reason and setParam
  // returns false). ---------------------------------------------------------------------------

  /// Sets a declared parameter from text, strictly parsed and range-checked.
  /// @return "" on success, else the reason (naming the parameter and its range); nothing
  /// changes then.
  std::string setParameter(const std::string& name, const std::string& value) override;
  /// The current value as text ("" for a parameter this planner does not declare).
  std::string getParameter(const std::string& name) const;
  /// Every parameter's current value.
  const graph::PlannerSettings& settings() const { return params_; }
  Prediction prediction() const { return static_cast<Prediction>(params_.prediction); }

 protected:
  /// @param kind_name one of graph::graphPlannerKinds(): its defaults and declared parameters.
  GraphPlanner(const ompl::base::SpaceInformationPtr& si, const std::string& kind_name);

  /// Called once the best path of a solve is known (the graph holds it as best());
  /// `first_of_graph`: the first best path since the graph was built.
  virtual void afterBestPath(graph::TrajectoryGraph& /*graph*/, bool /*first_of_graph*/) {}
  /// Called after every committed step (and after a build, with `committed` false): counts the
  /// chains' homotopy classes; POSH also grows chains in lost classes.
  virtual void afterCommit(graph::TrajectoryGraph& graph, graph::ClassKeeper& keeper,
                           bool committed);

 private:
  struct Context;  // distance source and scene access, made in setup()
  /// Reads the start (the last one on the problem) and the goal (a GoalState, or a sampleable
  /// region sampled once per problem and goal object). `stepped`: a step of a running episode,
  /// where an invalid start, and a goal an obstacle passes over, are accepted; at the first
  /// solve a goal covered only by moving obstacles of our scene is accepted too.
  bool readStartAndGoal(Eigen::VectorXd& start, Eigen::VectorXd& goal,
                        ompl::base::PlannerStatus& status, bool stepped);
  /// An invalid goal that our scene's static obstacles and map leave clear (what covers it
  /// moves, and may be gone when the robot arrives); false without our scene.
  bool goalCoveredOnlyByMovingObstacles(const Eigen::VectorXd& goal) const;
  /// Builds the graph for start and goal; false when the condition fired first.
  bool buildGraph(const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
                  const ompl::base::PlannerTerminationCondition& ptc,
                  ompl::base::PlannerStatus& status);
  ompl::base::PlannerStatus optimizeAndReport(const ompl::base::PlannerTerminationCondition& ptc,
                                              const Eigen::VectorXd& goal, bool stepped);
  /// The dense plan as an OMPL path: states clamped to the bounds, the first a copy of the
  /// start state, the last a copy of the goal state.
  std::shared_ptr<ompl::geometric::PathGeometric> toOmplPath(
      const std::vector<Eigen::VectorXd>& states) const;
  /// Returns true when the space information accepts all of `path` (states in bounds and
  /// valid, its motion validator per segment: si->checkMotion, or with our
  /// SceneMotionValidator its polyline check validSegments(), which accepts only segments
  /// checkMotion accepts; with `times` (one per state, after the root) and a time-aware
  /// checker or validator, each segment at its own times); `prefix` is then unspecified.
  /// Otherwise copies into `prefix` the longest accepted prefix (the last valid point of the
  /// failing segment included), sets `failed_segment` to the failing segment's index and
  /// returns false; also false when `ptc` is given and fires.
  bool validPrefix(const ompl::geometric::PathGeometric& path, const std::vector<double>* times,
                   ompl::geometric::PathGeometric& prefix,
                   const ompl::base::PlannerTerminationCondition* ptc,
                   std::size_t* failed_segment = nullptr) const;
  /// Whether the space information can check a segment at the times the robot traverses it
  /// (our scene's motion validator, or an app's TimedValidityChecker).
  bool timedCheckAvailable() const;
  /// Re-optimises one chain seeded with `best` with denser checks and a larger margin until
  /// its path is valid; nullptr when the condition fires first or the rounds run out.
  std::shared_ptr<ompl::geometric::PathGeometric> refine(
      const graph::GraphPath& best, const Eigen::VectorXd& goal,
      const ompl::base::PlannerTerminationCondition& ptc) const;
  ompl::base::OptimizationObjectivePtr objective() const;
  /// The world's current time [s]: the scene's, or the app's timed checker's; 0 otherwise.
  double worldTime() const;
  /// Chain seeds from the seed_planner parameter (empty when none or when seeding found nothing).
  std::vector<std::vector<Eigen::VectorXd>> seedChains(
      const Eigen::VectorXd& start, const Eigen::VectorXd& goal, int chains,
      const ompl::base::PlannerTerminationCondition& ptc);
  void declareParameters();
  /// The row of `name` if this planner declares it, else nullptr.
  const graph::ParameterSpec* parameterSpec(const std::string& name) const;
  /// "" or why `name` cannot seed the chains (needs the planner registry, so not in the table).
  static std::string checkSeedPlanner(const std::string& name);
  /// "" or the reason setup() cannot go on; fills `ctx` on success.
  std::string makeContext(Context& ctx) const;
  /// The space-time search of the time model (graph::SpaceTimeSeeder) from `start` now: the
  /// graph's layers under arrival = earliest, and seeds if asked.
  graph::SeedPlan searchSpaceTime(const graph::TrajectoryGraphSettings& s,
                                  const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
                                  bool seeds, bool window);
  /// The request of searchSpaceTime() and rescueBestPath(): from `start` now to `goal`, at most
  /// `max_layers` layers, the window's box when `window`.
  graph::SeedRequest seedRequest(const graph::TrajectoryGraphSettings& s,
                                 const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
                                 int max_layers, bool window);
  /// search_regrowth: the best path collides under the prediction; a chain along the search's
  /// trajectory nearest it is grown (ClassKeeper::rescue). False when the search finds none.
  bool rescueBestPath();
  /// Receding horizon: after a commit, the window's far end moves one step down the
  /// cost-to-go (TrajectoryGraph::extendGoal), to the goal itself once it is a step away.
  void growWindow();
  /// Whether the world has a deadline: our scene's horizon, unless the graph's duration is set
  /// explicitly (total_time, support_states).
  bool deadlineKnown() const;
  /// The layers left to our scene's deadline (its horizon) from now, at least
  /// graph::kMinDeadlineLayers and at most s.support_states; s.support_states for other worlds
  /// or when the graph's duration is set explicitly.
  int deadlineLayers(const graph::TrajectoryGraphSettings& s) const;
  /// The speed a window plans for and passes its end at: the time model's seed speed over the
  /// arrival slack [m/s] (docs/design.md §4.2).
  double windowSpeed(const graph::TrajectoryGraphSettings& s) const;
  /// A window end `distance` [m] down the cost-to-go from `from`, and the velocity at `speed`
  /// [m/s] along the field's direction there (zero where the field ends).
  void windowEnd(const graph::CostToGo& field, const Eigen::Vector3d& from, double distance,
                 double speed, Eigen::VectorXd& end, Eigen::VectorXd& velocity) const;
  /// ClassKeeper::WayFinder over the graph's remaining layers, root to goal node.
  bool findWays(const std::vector<std::vector<Eigen::VectorXd>>& guides,
                std::vector<std::vector<Eigen::VectorXd>>& ways);
  /// The receding horizon's cost-to-go to `goal`, made on first use per goal; nullptr when the
  /// world has no finite box.
  const graph::CostToGo* costToGo(const Eigen::VectorXd& goal);
  void makeDistance(Context& ctx) const;
  /// Samples an isValid-only checker's world again (a kept graph's next solve).
  void resampleWorld();

  const graph::GraphPlannerKind& kind_;
  graph::PlannerSettings params_;
  std::string setup_error_;
  std::unique_ptr<Context> context_;
  std::unique_ptr<graph::TrajectoryGraph> graph_;
  graph::ClassKeeper class_keeper_;  // counts classes every step; regrows them (POSH only)
  Eigen::VectorXd root_position_;    // the start position the graph's root was given
  Eigen::VectorXd built_goal_;       // the goal position the graph was built for
  bool stepped_ = false;             // commitStep() ran since the graph was built
  bool windowed_ = false;            // the graph ends at a receding horizon's window end
  bool window_owed_ = false;         // whole route only because no commitStep came yet
  bool online_ = false;              // setOnline(true), or commitStep() ran
  int window_rebuild_layer_ = 0;     // windowed: the root layer from which solve() rebuilds
  bool growing_ = false;             // windowed: the graph grows a layer per commit
  bool no_way_ = false;              // the time model's search found no way at the build
  bool had_best_path_ = false;       // a best path was found since the graph was built
  bool problem_changed_ = true;      // setProblemDefinition() since the last build
  const ompl::base::Goal* sampled_goal_of_ = nullptr;  // the region goal_state_ was drawn from
  solver::LevenbergMarquardtSummary last_summary_;
  std::vector<Eigen::VectorXd> last_states_;
  std::vector<double> last_times_;
  bool last_feasible_ = false;
  PlanCheck last_check_;
  // The start (owned by the ProblemDefinition) and goal states of the current solve.
  const ompl::base::State* start_state_ = nullptr;
  ompl::base::State* goal_state_ = nullptr;
  // Read by OMPL's progress-property thread (ompl::tools::Benchmark) while solve() writes them.
  std::atomic<double> last_cost_{std::numeric_limits<double>::infinity()};  // reported path
  std::atomic<int> total_iterations_{0};
};

}  // namespace posh::planners
