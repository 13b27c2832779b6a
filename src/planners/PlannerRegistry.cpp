#include "posh/planners/PlannerRegistry.h"

#include <functional>
#include <stdexcept>

#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTXstatic.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>

#include "posh/planners/GraphPlanner.h"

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
      {"PRMstar", make<og::PRMstar>()},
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
    // The graph planners say why a value is rejected; OMPL's setParam only says that it was.
    if (auto* graph_planner = dynamic_cast<GraphPlanner*>(&planner)) {
      const std::string error = graph_planner->setParameter(key, value);
      if (!error.empty()) {
        throw std::invalid_argument("planner " + planner.getName() + ": " + error);
      }
      continue;
    }
    if (!params.setParam(key, value)) {
      // The declared range (e.g. "none,constant_velocity,oracle") says what would be accepted.
      const std::string range = params.getParam(key)->getRangeSuggestion();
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
