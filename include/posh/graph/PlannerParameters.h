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

#include <string>
#include <variant>
#include <vector>

#include "posh/graph/TrajectoryGraph.h"

namespace posh::graph {

/// Everything a graph planner can be configured with: the graph's settings and the planner's
/// own (0 = automatic where noted). The defaults here are the documented defaults.
struct PlannerSettings {
  /// The graph's settings; graph.time_aware follows `prediction` (on by default).
  TrajectoryGraphSettings graph = [] {
    TrajectoryGraphSettings g;
    g.time_aware = true;
    return g;
  }();
  int support_states = 0;       ///< N; 0 = the scene's horizon layers (or 20)
  double total_time = 0.0;      ///< start to goal [s]; 0 = the scene's horizon (or 10 s)
  int path_density = 5;         ///< interpolated states per edge of the returned path
  double sdf_resolution = 0.0;  ///< cell of the field sampled from isValid [m]; 0 = auto
  std::string seed_planner;     ///< "" = half-ellipses, "sampler", or an OMPL planner name
  double seed_time = 0.05;      ///< time for each seeding planner run [s]
  /// What the obstacle factors know of the future, an index into none | constant_velocity |
  /// oracle (planners::Prediction); anything but none also sets graph.time_aware. The default
  /// is constant_velocity: with the robot held to its max_speed, the paper's frozen view (none)
  /// trails it on every generated family (POSH 30 / 75 / 0 % against 50 / 90 / 95 % on
  /// forest / passage / crossing seeds 0-19, docs/benchmarks.md "Speed limit").
  int prediction = 1;
  /// constant_velocity: the window of observed positions the velocity is fitted over [s]
  /// (scene::SceneDistanceOptions::history_window); 0 = the velocity observed now.
  double prediction_window = 0.0;
  /// The online step rule's fallback for an infeasible plan, an index into none | brake | evade
  /// (online::steps::Fallback); read by online episodes, not by the planner. evade: collided
  /// runs 10 -> 1 of 60 on families seeds 100-119 and 9 -> 1 on seeds 120-139, with
  /// switch_margin 0.1 (docs/benchmarks.md, "Fallback and class hysteresis").
  int fallback = 2;
};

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
  /// Only declared by planners with several chains (not GPMP2).
  bool multiChainOnly() const { return multi_chain_only_; }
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
  ParameterSpec& multiChainOnly(bool on) {
    multi_chain_only_ = on;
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
  bool multi_chain_only_ = false;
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
/// parameter, the GPMP2-less ones marked.
std::string plannerParametersMarkdown();

/// A real as the parameters print it: "C" locale, 15 significant digits unless 17 are needed
/// to read back the same double (OMPL's own doubles print with 6 and do not round-trip).
std::string formatReal(double value);

}  // namespace posh::graph
