#include "posh/graph/PlannerParameters.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <iomanip>
#include <limits>
#include <locale>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>

#include "posh/solver/LinearSolver.h"
#include "posh/util/Limits.h"

namespace posh::graph {

namespace {

using S = PlannerSettings;

// Accessor pair for a member expression of PlannerSettings (captureless, so they convert to
// the function pointers of ParameterSpec::Field).
#define POSH_PARAM_FIELD(member)                                                        \
  {                                                                                     \
    [](const S& s) { return s.member; },                                                \
        [](S& s, std::decay_t<decltype(std::declval<S&>().member)> v) { s.member = v; } \
  }

// The table. Ranges are what the planners accept; they were chosen so that every default and
// every value in config/bench.yaml is inside (tests/graph/test_planner_parameters.cpp) and
// values that break the maths later (a 1e300 s horizon, a zero noise) are rejected up front.
std::vector<ParameterSpec> makeTable() {
  using P = ParameterSpec;
  std::vector<ParameterSpec> t;
  t.push_back(
      P::integer("chains", POSH_PARAM_FIELD(graph.chains), 1, 64, "N_I: chains of the graph")
          .requires(kSeveralChains));
  t.push_back(P::real("interconnect_ratio", POSH_PARAM_FIELD(graph.interconnect_ratio), 0.0, 1.0,
                      "R_I: fraction of layers with cross edges between adjacent chains")
                  .requires(kSeveralChains)
                  .step(0.25));
  t.push_back(P::real("interconnect_noise", POSH_PARAM_FIELD(graph.interconnect_noise), 1e-3, 1e6,
                      "Q_I: Qc scale of the cross-edge GP priors; large values let chains "
                      "keep different sides of an obstacle")
                  .requires(kSeveralChains)
                  .step(10.0));
  t.push_back(P::real("ellipse_ratio", POSH_PARAM_FIELD(graph.ellipse_ratio), 0.0, 10.0,
                      "largest minor radius of the initial half-ellipses, as a fraction of "
                      "half the start-goal distance")
                  .requires(kSeveralChains)
                  .step(0.1));
  t.push_back(P::boolean("keep_classes", POSH_PARAM_FIELD(graph.keep_classes),
                         "2D: after each step, grow chains from the robot in missing homotopy "
                         "classes when the chains cover fewer than N_I")
                  .requires(kSeveralChains | kKeptGraph));
  t.push_back(P::integer("regrow_period", POSH_PARAM_FIELD(graph.regrow_period), 1, 1000,
                         "keep_classes: steps between regrowth attempts while classes are "
                         "missing (at once when the class count drops)")
                  .requires(kSeveralChains | kKeptGraph));
  t.push_back(P::integer("support_states", POSH_PARAM_FIELD(support_states), 2,
                         util::kMaxSupportStates,
                         "N: time steps from start to goal; 0 = the scene's horizon layers (" +
                             std::to_string(kFallbackSupportStates) + " without a scene)")
                  .zeroIsAuto());
  t.push_back(P::real("total_time", POSH_PARAM_FIELD(total_time), 0.01, 3600.0,
                      "time from start to goal [s]; 0 = the scene's horizon (" +
                          formatReal(kFallbackTotalTime) + " s without a scene)")
                  .zeroIsAuto()
                  .step(1.0));
  t.push_back(P::enumeration(
      "arrival", {"fixed", "earliest"},
      {[](const S& s) { return s.arrival; }, [](S& s, int i) { s.arrival = i; }},
      "when the graph reaches the goal: fixed = at total_time (the paper: the scene's horizon); "
      "earliest = arrival_slack times the earliest collision-free arrival a space-time search "
      "finds against the predicted obstacles, then hold at the goal (fixed when it finds none)"));
  t.push_back(P::real("arrival_slack", POSH_PARAM_FIELD(arrival_slack), 1.0, 10.0,
                      "arrival = earliest: the graph's arrival time over the earliest one the "
                      "search finds (room for the optimisation to keep clear)")
                  .step(0.05));
  t.push_back(P::real("window", POSH_PARAM_FIELD(window), 1.0, 3600.0,
                      "receding horizon [s], arrival = earliest: a goal further than the robot "
                      "covers in this long is planned to the window's end along the static "
                      "world's cost-to-go, rebuilt ahead when half of it is behind; 0 = the "
                      "whole horizon")
                  .zeroIsAuto()
                  .step(5.0));
  t.push_back(P::boolean("window_growth", POSH_PARAM_FIELD(window_growth),
                         "window: the graph grows one layer at its far end per committed step "
                         "(rebuilt after two windows of steps); 0 = rebuilt every half window, "
                         "as GPMP2 and GPMPGraph always are")
                  .requires(kSeveralChains | kKeptGraph));
  t.push_back(P::boolean("space_time_seeds", POSH_PARAM_FIELD(space_time_seeds),
                         "seed the chains from the space-time search against the predicted "
                         "obstacles, each kept near its half-ellipse, instead of the half-"
                         "ellipses themselves (chains whose seed repeats another's homotopy "
                         "class keep their ellipse)")
                  .requires(kSeveralChains));
  t.push_back(P::boolean("search_regrowth", POSH_PARAM_FIELD(search_regrowth),
                         "keep_classes: chains grown from the robot follow the space-time "
                         "search's collision-free ways under the prediction: a regrowth "
                         "candidate becomes the way nearest it in its class, and a best path "
                         "that collides is answered by the way nearest it, planned along at once")
                  .requires(kSeveralChains | kKeptGraph));
  t.push_back(P::real("max_speed", POSH_PARAM_FIELD(graph.max_speed), util::kMinRobotSpeed,
                      util::kMaxSpeed,
                      "fastest the robot moves [m/s]: edges faster than this are infeasible; "
                      "0 = the scene robot's max_speed (unlimited without a scene)")
                  .zeroIsAuto()
                  .step(0.5));
  t.push_back(P::integer("check_inter", POSH_PARAM_FIELD(graph.check_inter), 0, 100,
                         "interpolated obstacle checks per edge"));
  t.push_back(P::real("qc", POSH_PARAM_FIELD(graph.qc), 1e-6, 1e6,
                      "GP acceleration power spectral density, Qc = qc I [m^2 s^-3]")
                  .step(0.1));
  t.push_back(P::real("obstacle_sigma", POSH_PARAM_FIELD(graph.obstacle_sigma), 1e-4, 100.0,
                      "sigma_obs: obstacle factor standard deviation [m]")
                  .step(0.01));
  t.push_back(P::real("safety_distance", POSH_PARAM_FIELD(graph.safety_distance), 0.0, 100.0,
                      "epsilon: clearance beyond the robot radius the obstacle cost asks for "
                      "[m]")
                  .step(0.1));
  t.push_back(P::integer("lm_max_iterations", POSH_PARAM_FIELD(graph.lm.max_iterations), 1, 10000,
                         "Levenberg-Marquardt step attempts per solve"));
  t.push_back(P::real("lm_relative_tolerance", POSH_PARAM_FIELD(graph.lm.relative_tolerance), 0.0,
                      1.0,
                      "LM stops when an accepted step lowers the cost by less than this "
                      "fraction (first solve)")
                  .step(1e-5));
  t.push_back(P::real("lm_replan_relative_tolerance",
                      POSH_PARAM_FIELD(graph.replan_relative_tolerance), 0.0, 1.0,
                      "the same for every warm-started replan after the first solve")
                  .step(1e-4));
  // Setting the initial damping also sets its floor (see LevenbergMarquardtOptions).
  t.push_back(P::real("lm_lambda_initial",
                      {[](const S& s) { return s.graph.lm.lambda_initial; },
                       [](S& s, double v) {
                         s.graph.lm.lambda_initial = v;
                         s.graph.lm.lambda_min = v;
                       }},
                      1e-12, 1e10, "initial LM damping (also its floor)")
                  .step(1e-5));
  t.push_back(P::enumeration(
      "linear_solver", solver::linearSolverNames(),
      {[](const S& s) {
         const auto names = solver::linearSolverNames();
         return static_cast<int>(std::find(names.begin(), names.end(), s.graph.lm.linear_solver) -
                                 names.begin());
       },
       [](S& s, int i) { s.graph.lm.linear_solver = solver::linearSolverNames()[i]; }},
      "sparse back-end of the LM normal equations"));
  t.push_back(P::enumeration(
      "prediction", {"none", "constant_velocity", "oracle"},
      {[](const S& s) { return s.prediction; }, [](S& s, int i) { s.prediction = i; }},
      "what the obstacle factors know of the obstacles' future: none (the paper: poses now), "
      "constant_velocity (extrapolated from now), oracle (the true future; a benchmark "
      "ceiling only)"));
  t.push_back(P::real("prediction_window", POSH_PARAM_FIELD(prediction_window), 0.0, 60.0,
                      "constant_velocity: the velocity is a least-squares fit over the "
                      "positions observed in the last this many seconds [s]; 0 = the velocity "
                      "observed now")
                  .step(0.5));
  t.push_back(P::real("prediction_growth", POSH_PARAM_FIELD(graph.prediction_growth), 0.0, 100.0,
                      "growth of the safety distance with look-ahead [m/s]: a point s seconds "
                      "ahead wants safety_distance + min(prediction_growth s, "
                      "prediction_growth_cap)")
                  .step(0.05));
  t.push_back(P::real("prediction_growth_cap", POSH_PARAM_FIELD(graph.prediction_growth_cap), 0.0,
                      100.0, "largest extra safety distance of prediction_growth [m]")
                  .step(0.1));
  t.push_back(P::real("switch_margin", POSH_PARAM_FIELD(graph.switch_margin), 0.0, 0.99,
                      "hysteresis: after a step, the best path changes homotopy class only "
                      "for a path cheaper by this fraction of the committed path's cost (or "
                      "feasible where it is not); 0 = always the cheapest")
                  .requires(kSeveralChains | kKeptGraph)  // one path has no class to switch to
                  .step(0.05));
  t.push_back(P::enumeration("fallback", {"none", "brake", "evade", "orca"},
                             POSH_PARAM_FIELD(fallback),
                             "online episodes: when the plan is infeasible and its next step "
                             "comes closer to the predicted obstacles than a fallback motion, "
                             "brake and hold, evade along the predicted clearance gradient, or "
                             "take ORCA's velocity nearest the plan's step (the ORCA planner's "
                             "defaults, the planner's safety_distance); none = follow the plan"));
  t.push_back(P::real("fallback_margin", POSH_PARAM_FIELD(fallback_margin), 0.0, 10.0,
                      "online episodes: the fallback may replace an infeasible plan's step "
                      "whose predicted clearance is below this [m]; 0 = only a step predicted "
                      "to collide")
                  .step(0.05));
  t.push_back(P::integer("evade_directions", POSH_PARAM_FIELD(evade_directions), 0, 360,
                         "online episodes, fallback=evade: stopping points in this many "
                         "directions at half and full max_speed * dt compete with the gradient "
                         "ascent for the most predicted clearance; 0 = the ascent alone"));
  t.push_back(P::real("sdf_resolution", POSH_PARAM_FIELD(sdf_resolution), 1e-3, 100.0,
                      "cell of the distance field sampled from an isValid-only checker [m]; "
                      "0 = 1/256 of the largest bound extent (1/64 in 3D)")
                  .zeroIsAuto()
                  .step(0.05));
  t.push_back(P::text("seed_planner", POSH_PARAM_FIELD(seed_planner),
                      "empty, sampler, or an OMPL planner name",
                      "chain seeding: empty = half-ellipses; sampler = one valid via-point per "
                      "chain; a planner name (e.g. RRTConnect) = one path of it per chain")
                  .requires(kSeveralChains));
  t.push_back(P::real("seed_time", POSH_PARAM_FIELD(seed_time), 1e-3, 60.0,
                      "time for each seeding planner run [s]")
                  .step(0.01));
  t.push_back(P::integer("path_density", POSH_PARAM_FIELD(path_density), 0, 1000,
                         "GP-interpolated states per edge in the returned path"));
  static_assert(static_cast<int>(solver::LambdaPolicy::Fixed) == 0 &&
                    static_cast<int>(solver::LambdaPolicy::Nielsen) == 1 &&
                    static_cast<int>(solver::LambdaPolicy::GainRatio) == 2 &&
                    static_cast<int>(solver::LambdaPolicy::RejectedFloor) == 3,
                "lm_lambda_policy's names follow solver::LambdaPolicy");
  t.push_back(P::enumeration(
      "lm_lambda_policy", {"fixed", "nielsen", "gain_ratio", "rejected_floor"},
      {[](const S& s) { return static_cast<int>(s.graph.lm.lambda_policy); },
       [](S& s, int i) { s.graph.lm.lambda_policy = static_cast<solver::LambdaPolicy>(i); }},
      "LM damping after a step: fixed (x0.1 accepted, x10 rejected), nielsen, gain_ratio "
      "(an accepted step lowers it by its gain ratio), rejected_floor (not back to a rejected "
      "damping until a step's gain ratio is good)"));
  t.push_back(P::boolean("lm_warm_damping", POSH_PARAM_FIELD(graph.warm_damping),
                         "a replan's LM starts at the damping the last one converged with"));
  return t;
}

#undef POSH_PARAM_FIELD

// The words separated by `separator` ("a | b | c").
std::string joined(const std::vector<std::string>& words, const char* separator) {
  std::string s;
  for (const auto& w : words) s += (s.empty() ? "" : separator) + w;
  return s;
}

bool isWhitespace(char c) {
  return std::isspace(static_cast<unsigned char>(c)) != 0;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// Whole-string parse of a real; "" or why not. from_chars is locale-independent and reports
// overflow; nan and inf are rejected here explicitly.
std::string parseReal(const std::string& text, double& out) {
  if (text.empty() || isWhitespace(text.front()) || isWhitespace(text.back()))
    return "is not a number";
  const char* first = text.data();
  if (*first == '+') ++first;  // from_chars does not take a leading '+'
  const char* last = text.data() + text.size();
  const auto [end, ec] = std::from_chars(first, last, out);
  if (ec == std::errc::result_out_of_range) return "is out of the range of a double";
  if (ec != std::errc() || end != last) return "is not a number";
  if (!std::isfinite(out)) return "is not a finite number";
  return "";
}

}  // namespace

std::string formatReal(double value) {
  // The shortest of 15 or 17 significant digits that reads back as the same double.
  for (const int digits : {15, 17}) {
    std::ostringstream s;
    s.imbue(std::locale::classic());
    s << std::setprecision(digits) << value;
    double back = 0;
    if (digits == 17 || (parseReal(s.str(), back).empty() && back == value)) return s.str();
  }
  return "";
}

// ---- building rows ----------------------------------------------------------------------------

ParameterSpec ParameterSpec::integer(std::string name, IntField field, long long min, long long max,
                                     std::string description) {
  ParameterSpec p;
  p.name_ = std::move(name);
  p.type_ = ParameterType::Integer;
  p.min_ = static_cast<double>(min);
  p.max_ = static_cast<double>(max);
  p.description_ = std::move(description);
  p.field_ = field;
  return p;
}

ParameterSpec ParameterSpec::real(std::string name, RealField field, double min, double max,
                                  std::string description) {
  ParameterSpec p;
  p.name_ = std::move(name);
  p.type_ = ParameterType::Real;
  p.min_ = min;
  p.max_ = max;
  p.description_ = std::move(description);
  p.field_ = field;
  return p;
}

ParameterSpec ParameterSpec::boolean(std::string name, BoolField field, std::string description) {
  ParameterSpec p;
  p.name_ = std::move(name);
  p.type_ = ParameterType::Boolean;
  p.description_ = std::move(description);
  p.field_ = field;
  return p;
}

ParameterSpec ParameterSpec::enumeration(std::string name, std::vector<std::string> choices,
                                         EnumField field, std::string description) {
  ParameterSpec p;
  p.name_ = std::move(name);
  p.type_ = ParameterType::Enum;
  p.choices_ = std::move(choices);
  p.description_ = std::move(description);
  p.field_ = field;
  return p;
}

ParameterSpec ParameterSpec::text(std::string name, TextField field, std::string range_text,
                                  std::string description) {
  ParameterSpec p;
  p.name_ = std::move(name);
  p.type_ = ParameterType::Text;
  p.range_text_ = std::move(range_text);
  p.description_ = std::move(description);
  p.field_ = field;
  return p;
}

// ---- describing ---------------------------------------------------------------------------

std::string ParameterSpec::typeName() const {
  switch (type_) {
    case ParameterType::Integer:
      return "integer";
    case ParameterType::Real:
      return "real";
    case ParameterType::Boolean:
      return "bool";
    case ParameterType::Enum:
      return "enum";
    case ParameterType::Text:
      return "string";
  }
  return "real";
}

std::string ParameterSpec::rangeText() const {
  switch (type_) {
    case ParameterType::Integer:
    case ParameterType::Real: {
      const bool is_int = type_ == ParameterType::Integer;
      auto num = [&](double v) {
        return is_int ? std::to_string(static_cast<long long>(v)) : formatReal(v);
      };
      const std::string range = "[" + num(min_) + ", " + num(max_) + "]";
      return zero_is_auto_ ? "0 (auto) or " + range : range;
    }
    case ParameterType::Boolean:
      return "0 | 1 | true | false";
    case ParameterType::Enum:
      return joined(choices_, " | ");
    case ParameterType::Text:
      return range_text_;
  }
  return "";
}

std::string ParameterSpec::omplRange() const {
  switch (type_) {
    case ParameterType::Integer:
      return std::to_string(static_cast<long long>(zero_is_auto_ ? 0.0 : min_)) + ":" +
             std::to_string(static_cast<long long>(max_));
    case ParameterType::Real: {
      const double lo = zero_is_auto_ ? 0.0 : min_;
      const double step = step_ > 0 ? step_ : (max_ - lo) / 10.0;
      return formatReal(lo) + ":" + formatReal(step) + ":" + formatReal(max_);
    }
    case ParameterType::Boolean:
      return "0,1";
    case ParameterType::Enum:
      return joined(choices_, ",");
    case ParameterType::Text:
      return "";
  }
  return "";
}

std::string ParameterSpec::defaultValue() const {
  return get(PlannerSettings{});
}

// ---- reading and writing ------------------------------------------------------------------

std::string ParameterSpec::get(const PlannerSettings& settings) const {
  switch (type_) {
    case ParameterType::Integer:
      return std::to_string(std::get<IntField>(field_).get(settings));
    case ParameterType::Real:
      return formatReal(std::get<RealField>(field_).get(settings));
    case ParameterType::Boolean:
      return std::get<BoolField>(field_).get(settings) ? "1" : "0";
    case ParameterType::Enum: {
      const int i = std::get<EnumField>(field_).get(settings);
      return i >= 0 && i < static_cast<int>(choices_.size()) ? choices_[i] : std::string();
    }
    case ParameterType::Text:
      return std::get<TextField>(field_).get(settings);
  }
  return "";
}

std::string ParameterSpec::rangeError(const std::string& value_text, const std::string& why) const {
  std::string what;
  switch (type_) {
    case ParameterType::Integer:
      what = "an integer in " + rangeText();
      break;
    case ParameterType::Real:
      what = "a real in " + rangeText();
      break;
    case ParameterType::Boolean:
    case ParameterType::Enum:
      what = "one of " + rangeText();
      break;
    case ParameterType::Text:
      what = rangeText();
      break;
  }
  return name_ + ": '" + value_text + "' " + (why.empty() ? "is out of range" : why) + "; " +
         name_ + " must be " + what;
}

std::string ParameterSpec::checkNumber(double value, const std::string& value_text) const {
  if (!std::isfinite(value)) return rangeError(value_text, "is not a finite number");
  if (zero_is_auto_ && value == 0.0) return "";
  if (value < min_ || value > max_) return rangeError(value_text, "");
  return "";
}

std::string ParameterSpec::setInteger(PlannerSettings& settings, long long value) const {
  if (type_ != ParameterType::Integer) return name_ + " is not an integer parameter";
  const std::string error = checkNumber(static_cast<double>(value), std::to_string(value));
  if (!error.empty()) return error;
  std::get<IntField>(field_).set(settings, static_cast<int>(value));
  return "";
}

std::string ParameterSpec::setReal(PlannerSettings& settings, double value) const {
  if (type_ != ParameterType::Real) return name_ + " is not a real parameter";
  const std::string error = checkNumber(value, formatReal(value));
  if (!error.empty()) return error;
  std::get<RealField>(field_).set(settings, value);
  return "";
}

std::string ParameterSpec::setBoolean(PlannerSettings& settings, bool value) const {
  if (type_ != ParameterType::Boolean) return name_ + " is not a bool parameter";
  std::get<BoolField>(field_).set(settings, value);
  return "";
}

std::string ParameterSpec::set(PlannerSettings& settings, const std::string& text) const {
  switch (type_) {
    case ParameterType::Integer: {
      // Digits only; a real written for an integer ("1e3") is taken when it is integral, so
      // that 1e9 is reported as out of range rather than as 1.
      long long v = 0;
      const char* first = text.data();
      const char* last = text.data() + text.size();
      if (first != last && *first == '+') ++first;
      const auto [end, ec] = std::from_chars(first, last, v);
      if (ec == std::errc() && end == last && first != last) return setInteger(settings, v);
      double r = 0;
      const std::string why = parseReal(text, r);
      if (!why.empty()) return rangeError(text, why);
      if (r != std::floor(r)) return rangeError(text, "is not an integer");
      const std::string error = checkNumber(r, text);
      if (!error.empty()) return error;
      return setInteger(settings, static_cast<long long>(r));
    }
    case ParameterType::Real: {
      double v = 0;
      const std::string why = parseReal(text, v);
      if (!why.empty()) return rangeError(text, why);
      const std::string error = checkNumber(v, text);
      if (!error.empty()) return error;
      std::get<RealField>(field_).set(settings, v);
      return "";
    }
    case ParameterType::Boolean: {
      const std::string l = lower(text);
      if (l == "1" || l == "true") return setBoolean(settings, true);
      if (l == "0" || l == "false") return setBoolean(settings, false);
      return rangeError(text, "is not a bool");
    }
    case ParameterType::Enum: {
      const auto it = std::find(choices_.begin(), choices_.end(), text);
      if (it == choices_.end()) return rangeError(text, "is not a valid value");
      std::get<EnumField>(field_).set(settings, static_cast<int>(it - choices_.begin()));
      return "";
    }
    case ParameterType::Text:
      std::get<TextField>(field_).set(settings, text);
      return "";
  }
  return rangeError(text, "");
}

std::string ParameterSpec::check(const PlannerSettings& settings) const {
  switch (type_) {
    case ParameterType::Integer: {
      const int v = std::get<IntField>(field_).get(settings);
      return checkNumber(v, std::to_string(v));
    }
    case ParameterType::Real: {
      const double v = std::get<RealField>(field_).get(settings);
      return checkNumber(v, formatReal(v));
    }
    case ParameterType::Enum:
      return get(settings).empty() ? name_ + ": the stored value is not one of " + rangeText() : "";
    case ParameterType::Boolean:
    case ParameterType::Text:
      return "";
  }
  return "";
}

std::string ParameterSpec::plannersText() const {
  if (required_features_ == 0) return "";
  std::vector<std::string> names;
  for (const auto& kind : graphPlannerKinds()) {
    if (appliesTo(kind)) names.emplace_back(kind.name);
  }
  return joined(names, " and ");
}

// ---- the planners and their settings --------------------------------------------------------

const std::vector<GraphPlannerKind>& graphPlannerKinds() {
  static const std::vector<GraphPlannerKind> kinds = {
      {"POSH", kSeveralChains | kKeptGraph},
      {"GPMP2", 0u},
      {"GPMPGraph", kSeveralChains},
  };
  return kinds;
}

const GraphPlannerKind& graphPlannerKind(const std::string& name) {
  for (const auto& kind : graphPlannerKinds()) {
    if (name == kind.name) return kind;
  }
  throw std::invalid_argument("no graph planner '" + name + "'");
}

PlannerSettings defaultPlannerSettings(const GraphPlannerKind& kind) {
  PlannerSettings s;
  if (!kind.has(kSeveralChains)) s.graph.chains = 1;
  // The baselines keep the rebuilt window: growth cost GPMP2 3 and GPMPGraph 10 of the 208
  // tuning episodes (families seeds 100-139 and the 88 tuning windows).
  if (!kind.has(kKeptGraph)) s.window_growth = false;
  return s;
}

TrajectoryGraphSettings resolveGraphSettings(const PlannerSettings& p, const PlanningWorld& world) {
  TrajectoryGraphSettings s = p.graph;
  const double horizon = p.total_time > 0             ? p.total_time
                         : world.horizon_duration > 0 ? world.horizon_duration
                                                      : kFallbackTotalTime;
  s.support_states = p.support_states > 0        ? p.support_states
                     : world.horizon_layers >= 2 ? world.horizon_layers
                                                 : kFallbackSupportStates;
  s.dt = horizon / s.support_states;
  s.robot_radius = world.robot_radius;
  if (s.max_speed <= 0) s.max_speed = world.robot_max_speed;
  // The factors query their own time unless the paper's frozen view is asked for or the source
  // has no clock.
  s.time_aware = p.prediction != 0 && world.knows_time;
  s.max_obstacles = world.obstacles;
  s.lower = world.lower;
  s.upper = world.upper;
  return s;
}

// ---- the table ----------------------------------------------------------------------------

const std::vector<ParameterSpec>& plannerParameters() {
  static const std::vector<ParameterSpec> table = makeTable();
  return table;
}

const ParameterSpec* findPlannerParameter(const std::string& name) {
  for (const auto& p : plannerParameters()) {
    if (p.name() == name) return &p;
  }
  return nullptr;
}

std::string setPlannerParameter(PlannerSettings& settings, const std::string& name,
                                const std::string& value) {
  const ParameterSpec* spec = findPlannerParameter(name);
  if (spec == nullptr) {
    std::string names;
    for (const auto& p : plannerParameters()) names += (names.empty() ? "" : ", ") + p.name();
    return "no planner parameter '" + name + "'; the parameters: " + names;
  }
  return spec->set(settings, value);
}

std::string checkPlannerSettings(const PlannerSettings& settings) {
  for (const auto& p : plannerParameters()) {
    std::string error = p.check(settings);
    if (!error.empty()) return error;
  }
  return "";
}

std::string plannerParametersMarkdown() {
  std::ostringstream md;
  md << "| Parameter | Type | Default | Range | Description |\n";
  md << "|---|---|---|---|---|\n";
  for (const auto& p : plannerParameters()) {
    std::string range = p.rangeText();
    // A '|' inside a cell ends the cell in Markdown.
    std::string cell;
    for (char c : range) cell += c == '|' ? std::string("\\|") : std::string(1, c);
    const std::string def = p.defaultValue();
    md << "| `" << p.name() << "` | " << p.typeName() << " | "
       << (def.empty() ? std::string("(empty)") : "`" + def + "`") << " | " << cell << " | "
       << p.description()
       << (p.plannersText().empty() ? std::string() : " (" + p.plannersText() + " only)") << " |\n";
  }
  return md.str();
}

}  // namespace posh::graph
