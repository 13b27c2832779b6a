#pragma once
/// @file
/// The parameters of the graph planners (POSH, GPMP2, GPMPGraph): one table, the single source
/// of each parameter's name, type, default, range and description. It generates the OMPL
/// declarations (with their range suggestions), the checks of the planners' setters, the checks
/// of the TrajectoryGraph constructor, the `--set` and config-file validation, and the README
/// parameter table (`posh params --markdown`). No OMPL here: the graph layer checks its
/// settings with the same ranges.
///
/// Adding a parameter is one row in plannerParameters() (src/graph/PlannerParameters.cpp); an
/// enumeration is a row with its choices and two accessors, e.g.
///
///   enumeration("prediction", {"none", "constant_velocity", "oracle"},
///               [](const PlannerSettings& s) { return static_cast<int>(s.graph.prediction); },
///               [](PlannerSettings& s, int i) { s.graph.prediction = Prediction(i); },
///               "how obstacle factors predict obstacle motion")

#include <Eigen/Core>
#include <string>
#include <variant>
#include <vector>

#include "posh/graph/TrajectoryGraph.h"

namespace posh::graph {

/// Everything a graph planner can be configured with: the graph's settings and the planner's
/// own (0 = automatic where noted). The defaults here are the documented defaults; what the
/// graph is built with is resolveGraphSettings() of these. graph.support_states, graph.dt,
/// graph.time_aware, graph.robot_radius, graph.max_obstacles and the bounds are not parameters:
/// resolveGraphSettings() derives them, so their values here are never read.
struct PlannerSettings {
  TrajectoryGraphSettings graph;  ///< the graph's parameters (see the table)
  int support_states = 0;         ///< N; 0 = the scene's horizon layers (or the fallback)
  double total_time = 0.0;        ///< start to goal [s]; 0 = the scene's horizon (or fallback)
  int path_density = 5;           ///< interpolated states per edge of the returned path
  double sdf_resolution = 0.0;    ///< cell of the field sampled from isValid [m]; 0 = auto
  /// When the graph reaches the goal, an index into fixed | earliest: fixed = at total_time
  /// (the paper), earliest = arrival_slack times the earliest arrival the planner's space-time
  /// search finds against its predicted obstacles (docs/design.md §4.1).
  int arrival = 1;
  /// Graph arrival / earliest found arrival, >= 1. 1.1: on families seeds 100-139 (120
  /// episodes) POSH succeeded in 90.8 % (1.0: 84.2 %, 1.2: 86.7 %, fixed arrival: 88.3 %) and
  /// arrived 1.22-1.32 times the limit's earliest (fixed: 1.76-1.95).
  double arrival_slack = 1.1;
  bool space_time_seeds = true;  ///< chains seeded from that search (PlannerSettings::arrival)
  /// POSH with keep_classes: chains grown from the robot follow the space-time search's ways
  /// under the prediction (docs/design.md §4.3): a regrowth candidate becomes the way nearest
  /// it when that way is in its class, and a best path that collides is answered, in the same
  /// solve, by a chain along the way nearest it (ClassKeeper::rescue). On families seeds
  /// 100-179 and the 88 tuning windows (328 episodes): 296 successes, 292 without.
  bool search_regrowth = true;
  /// Receding horizon [s] (docs/design.md §4.2): with arrival = earliest, a goal further than
  /// the robot covers in this long is planned to a window end on the static cost-to-go instead,
  /// and the graph is rebuilt ahead when half of it is behind; 0 = the whole horizon. 10 s:
  /// POSH succeeded in 78 of the 88 tuning windows (75 with 20 s, which windows none of them),
  /// 105 of 120 family episodes at seeds 100-139 (109) and 18 of 20 routes at seeds 100-119
  /// (17), at about half the per-step cost (docs/benchmarks.md).
  double window = 10.0;
  /// With a window: the graph grows one layer at its far end per committed step, the window
  /// end moving one step down the cost-to-go (TrajectoryGraph::extendGoal), and is rebuilt only
  /// after two windows of steps (its pruned slots); false: rebuilt every half window. On the 88
  /// tuning windows 78 successes either way, time to goal over the earliest arrival 1.22
  /// against 1.30 (families seeds 100-139: 107 against 108, 1.19-1.28 against 1.25-1.32).
  /// POSH only: GPMP2 and GPMPGraph rebuild (defaultPlannerSettings), which suits them better.
  bool window_growth = true;
  std::string seed_planner;  ///< "" = half-ellipses, "sampler", or an OMPL planner name
  double seed_time = 0.05;   ///< time for each seeding planner run [s]
  /// What the obstacle factors know of the future, an index into none | constant_velocity |
  /// oracle (planners::Prediction); anything but none makes the graph time-aware
  /// (resolveGraphSettings). The default
  /// is constant_velocity: with the robot held to its max_speed, the paper's frozen view (none)
  /// trails it on every generated family (POSH 30 / 75 / 0 % against 50 / 90 / 95 % on
  /// forest / passage / crossing seeds 0-19, docs/benchmarks.md "Speed limit").
  int prediction = 1;
  /// constant_velocity: the window of observed positions the velocity is fitted over [s]
  /// (scene::SceneDistanceOptions::history_window); 0 = the velocity observed now.
  double prediction_window = 0.0;
  /// The online step rule's fallback for an infeasible plan, an index into none | brake | evade |
  /// orca
  /// (online::steps::Fallback); read by online episodes, not by the planner. evade: collided
  /// runs 10 -> 1 of 60 on families seeds 100-119 and 9 -> 1 on seeds 120-139, with
  /// switch_margin 0.1 (docs/benchmarks.md, "Fallback and class hysteresis").
  int fallback = 2;
  /// The step rule replaces an infeasible plan's step by the fallback when the step's predicted
  /// clearance (online::steps::predictedClearance) is below this [m] and the fallback's is
  /// higher; 0 = only a step predicted to collide. Read by online episodes.
  double fallback_margin = 0.1;
  /// evade: stopping points in this many directions at half and at full max_speed * dt are
  /// tried besides the gradient ascent, and the motion of most predicted clearance is taken
  /// (online::steps::evadeAmong); 0 = the ascent alone. Read by online episodes.
  int evade_directions = 16;
};

/// What a graph planner does with its graph, so that a parameter is declared only by the
/// planners where it does something. Bit flags.
enum PlannerFeature : unsigned {
  kSeveralChains = 1u,  ///< a graph of N_I chains (POSH, GPMPGraph); GPMP2 has one
  kKeptGraph = 2u,      ///< the whole graph is kept and stepped online (POSH)
};

/// One graph planner as the parameter table knows it: its OMPL name and its features.
struct GraphPlannerKind {
  const char* name;
  unsigned features;
  bool has(unsigned feature_mask) const { return (features & feature_mask) == feature_mask; }
};

/// POSH, GPMP2 and GPMPGraph, in that order: the one list of the graph planners' features.
const std::vector<GraphPlannerKind>& graphPlannerKinds();
/// The kind called `name`. @throws std::invalid_argument for another name.
const GraphPlannerKind& graphPlannerKind(const std::string& name);
/// The default settings of a planner of that kind: PlannerSettings{} with one chain for a
/// planner without kSeveralChains.
PlannerSettings defaultPlannerSettings(const GraphPlannerKind& kind);

/// What the planner knows of the world it plans in, for resolveGraphSettings().
struct PlanningWorld {
  int dimension = 2;
  double horizon_duration = 0.0;  ///< the scene's horizon [s]; 0 = none known
  int horizon_layers = 0;         ///< the scene's layers; 0 = none known
  double robot_radius = 0.0;      ///< [m]; 0 when the distance source includes the robot
  double robot_max_speed = 0.0;   ///< [m/s]; 0 = unknown
  int obstacles = 1;              ///< most obstacles one distance query returns
  /// Whether the distance source can answer at future times (our scene, an app's timed
  /// checker); a source that cannot is read at the current time whatever `prediction` says.
  bool knows_time = true;
  Eigen::Vector3d lower = Eigen::Vector3d::Constant(-1e300);  ///< workspace box [m]
  Eigen::Vector3d upper = Eigen::Vector3d::Constant(1e300);
};

/// The settings a graph is built with: the parameters, their automatic values resolved
/// (support states and total time from the scene or the fallbacks, max_speed from the robot),
/// time_aware from `prediction`, and the world's robot, obstacle count and bounds. The one
/// place these are derived.
TrajectoryGraphSettings resolveGraphSettings(const PlannerSettings& settings,
                                             const PlanningWorld& world);

enum class ParameterType { Integer, Real, Boolean, Enum, Text };

/// One row of the table. Values are read and written through accessors on PlannerSettings;
/// every write through the row is checked against its range.
class ParameterSpec {
 public:
  template <class T>
  struct Field {
    T (*get)(const PlannerSettings&);
    void (*set)(PlannerSettings&, T);
  };
  using IntField = Field<int>;
  using RealField = Field<double>;
  using BoolField = Field<bool>;
  using EnumField = Field<int>;  // the index of the value in choices()
  using TextField = Field<std::string>;

  const std::string& name() const { return name_; }
  ParameterType type() const { return type_; }
  const std::string& description() const { return description_; }
  /// "integer", "real", "bool", "enum", "string".
  std::string typeName() const;
  /// Human-readable range, e.g. "[1, 64]", "0 (auto) or [2, 10000]", "none | oracle".
  std::string rangeText() const;
  /// OMPL range suggestion ("1:64", "0.:0.1:1.", "0,1", "" for free text).
  std::string omplRange() const;
  /// The PlannerFeature bits a planner needs for this parameter to do something; it is
  /// declared only by those planners (0: every graph planner).
  unsigned requiredFeatures() const { return required_features_; }
  /// Whether a planner of that kind declares this parameter.
  bool appliesTo(const GraphPlannerKind& kind) const { return kind.has(required_features_); }
  /// "" when every graph planner declares it, else the names of those that do ("POSH").
  std::string plannersText() const;
  /// Enum: the valid values (computed when the row is made).
  const std::vector<std::string>& choices() const { return choices_; }
  /// The value in a default-constructed PlannerSettings, formatted as get() does.
  std::string defaultValue() const;

  /// The current value as text (integers in decimal, reals by formatReal(), bools 0 / 1); it
  /// reads back through set() as the same value.
  std::string get(const PlannerSettings& settings) const;
  /// Parses `text` strictly (an integer rejects 2.7 and 4abc; a real rejects nan, inf and
  /// overflow; an enum or bool rejects unknown words), checks the range and stores the value.
  /// @return "" on success, else the reason, naming the parameter and its range; nothing is
  /// stored then.
  std::string set(PlannerSettings& settings, const std::string& text) const;
  /// Typed setters with the same checks (for the planners' C++ setters).
  std::string setInteger(PlannerSettings& settings, long long value) const;
  std::string setReal(PlannerSettings& settings, double value) const;
  std::string setBoolean(PlannerSettings& settings, bool value) const;
  /// "" if the value held in `settings` is in range, else the reason.
  std::string check(const PlannerSettings& settings) const;

  // ---- building rows (see plannerParameters()) ------------------------------------------
  static ParameterSpec integer(std::string name, IntField field, long long min, long long max,
                               std::string description);
  static ParameterSpec real(std::string name, RealField field, double min, double max,
                            std::string description);
  static ParameterSpec boolean(std::string name, BoolField field, std::string description);
  static ParameterSpec enumeration(std::string name, std::vector<std::string> choices,
                                   EnumField field, std::string description);
  static ParameterSpec text(std::string name, TextField field, std::string range_text,
                            std::string description);
  /// 0 is accepted besides the range and means "automatic".
  ParameterSpec& zeroIsAuto() {
    zero_is_auto_ = true;
    return *this;
  }
  ParameterSpec& requires(unsigned feature_mask) {
    required_features_ = feature_mask;
    return *this;
  }
  /// Step of the OMPL range suggestion of a real (default (max - min) / 10).
  ParameterSpec& step(double s) {
    step_ = s;
    return *this;
  }

 private:
  ParameterSpec() = default;
  // "NAME: 'VALUE' WHY; NAME must be RANGE" (WHY defaults to "is out of range").
  std::string rangeError(const std::string& value_text, const std::string& why) const;
  std::string checkNumber(double value, const std::string& value_text) const;

  std::string name_;
  ParameterType type_ = ParameterType::Real;
  std::string description_;
  double min_ = 0.0, max_ = 0.0;
  bool zero_is_auto_ = false;
  unsigned required_features_ = 0;
  double step_ = 0.0;
  std::vector<std::string> choices_;
  std::string range_text_;  // Text rows only
  std::variant<IntField, RealField, BoolField, TextField> field_;
};

/// Every parameter of the graph planners, in documentation order.
const std::vector<ParameterSpec>& plannerParameters();

/// The row of that name, or nullptr.
const ParameterSpec* findPlannerParameter(const std::string& name);

/// Sets one parameter from text. @return "" or the reason (an unknown name lists the valid ones).
std::string setPlannerParameter(PlannerSettings& settings, const std::string& name,
                                const std::string& value);

/// "" if every parameter stored in `settings` is in its range, else the first reason.
std::string checkPlannerSettings(const PlannerSettings& settings);

/// The README table: | parameter | type | default | range | description |, one row per
/// parameter, those not every planner declares marked with the planners that do.
std::string plannerParametersMarkdown();

/// A real as the parameters print it: "C" locale, 15 significant digits unless 17 are needed
/// to read back the same double (OMPL's own doubles print with 6 and do not round-trip).
std::string formatReal(double value);

}  // namespace posh::graph
