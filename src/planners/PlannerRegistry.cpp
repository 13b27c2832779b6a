#include "posh/planners/PlannerRegistry.h"

#include <cmath>
#include <cstdlib>
#include <functional>
#include <optional>
#include <stdexcept>

#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTXstatic.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>

#include "posh/planners/GPMP2.h"
#include "posh/planners/GPMPGraph.h"
#include "posh/planners/ORCA.h"
#include "posh/planners/POSH.h"

namespace posh::planners {

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

using Factory = std::function<ob::PlannerPtr(const ob::SpaceInformationPtr&)>;

template <typename P>
Factory make() {
  return [](const ob::SpaceInformationPtr& si) { return std::make_shared<P>(si); };
}

const std::vector<std::pair<std::string, Factory>>& registry() {
  static const std::vector<std::pair<std::string, Factory>> r = {
      {"POSH", make<POSH>()},           {"GPMP2", make<GPMP2>()},
      {"GPMPGraph", make<GPMPGraph>()}, {"RRTXstatic", make<og::RRTXstatic>()},
      {"RRTstar", make<og::RRTstar>()}, {"RRTConnect", make<og::RRTConnect>()},
      {"BITstar", make<og::BITstar>()}, {"InformedRRTstar", make<og::InformedRRTstar>()},
      {"PRMstar", make<og::PRMstar>()}, {"ORCA", make<ORCA>()},
  };
  return r;
}

std::string join(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

const Factory& factory(const std::string& name) {
  for (const auto& [n, f] : registry()) {
    if (n == name) return f;
  }
  throw std::invalid_argument("unknown planner '" + name +
                              "'; valid planners: " + join(plannerNames()));
}

// A whole string as a finite number, or nothing.
std::optional<double> finiteNumber(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

// OMPL declares a numeric parameter's range as "lo:step:hi" (e.g. RRTConnect's range
// "0.:1.:10000."), a suggestion for GUIs, and converts a value with a lexical cast that accepts
// nan and inf and throws a message without the parameter's name. A numeric value must therefore
// be finite and not below lo; hi is not enforced (a workspace may be larger than OMPL assumed).
void checkOmplNumber(const ob::Planner& planner, const std::string& key, const std::string& value,
                     const std::string& range) {
  const auto first = range.find(':');
  if (first == std::string::npos || range.find(':', first + 1) == std::string::npos) return;
  const auto lo = finiteNumber(range.substr(0, first));
  if (!lo) return;
  const auto v = finiteNumber(value);
  if (!v) {
    throw std::invalid_argument("planner " + planner.getName() + ": " + key + ": '" + value +
                                "' is not a finite number (range " + range + ")");
  }
  if (*v < *lo) {
    throw std::invalid_argument("planner " + planner.getName() + ": " + key + ": '" + value +
                                "' is below the lower end of its range " + range);
  }
}

}  // namespace

std::vector<std::string> plannerNames() {
  std::vector<std::string> names;
  for (const auto& entry : registry()) names.push_back(entry.first);
  return names;
}

ob::PlannerPtr allocatePlanner(const std::string& name, const ob::SpaceInformationPtr& si) {
  return factory(name)(si);
}

ob::PlannerAllocator plannerAllocator(const std::string& name) {
  Factory f = factory(name);
  return [f](const ob::SpaceInformationPtr& si) { return f(si); };
}

void applyParameters(ob::Planner& planner, const std::map<std::string, std::string>& parameters) {
  auto& params = planner.params();
  for (const auto& [key, value] : parameters) {
    if (!params.hasParam(key)) {
      if (key == "time_aware" && params.hasParam("prediction")) {
        throw std::invalid_argument(
            "planner " + planner.getName() +
            ": parameter 'time_aware' was replaced by 'prediction' (none | constant_velocity | "
            "oracle); time_aware=0 is prediction=none, time_aware=1 is "
            "prediction=constant_velocity");
      }
      std::vector<std::string> names;
      params.getParamNames(names);
      throw std::invalid_argument("planner " + planner.getName() + " has no parameter '" + key +
                                  "'; its parameters: " + join(names));
    }
    // POSH's planners say why a value is rejected; OMPL's setParam only says that it was.
    if (auto* explained = dynamic_cast<ExplainedPlanner*>(&planner)) {
      const std::string error = explained->setParameter(key, value);
      if (!error.empty()) {
        throw std::invalid_argument("planner " + planner.getName() + ": " + error);
      }
      continue;
    }
    // The declared range (e.g. "0.:1.:10000.") says what would be accepted.
    const std::string range = params.getParam(key)->getRangeSuggestion();
    checkOmplNumber(planner, key, value, range);
    bool accepted = false;
    try {
      accepted = params.setParam(key, value);
    } catch (const std::exception& e) {
      throw std::invalid_argument("planner " + planner.getName() + ": " + key + "=" + value + ": " +
                                  e.what());
    }
    if (!accepted) {
      throw std::invalid_argument("planner " + planner.getName() + " rejected " + key + "=" +
                                  value + (range.empty() ? "" : " (range " + range + ")"));
    }
  }
}

std::string describeParameters(const ob::Planner& planner) {
  std::map<std::string, std::string> values;
  planner.params().getParams(values);
  std::string s;
  for (const auto& [k, v] : values) s += (s.empty() ? "" : ", ") + k + "=" + v;
  return s;
}

}  // namespace posh::planners
