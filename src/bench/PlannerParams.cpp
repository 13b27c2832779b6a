#include "PlannerParams.h"

#include <algorithm>

#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>

#include "posh/planners/GraphPlanner.h"
#include "posh/planners/PlannerRegistry.h"

namespace posh::bench::detail {

namespace ob = ompl::base;

ob::PlannerPtr probePlanner(const std::string& name) {
  auto space = std::make_shared<ob::RealVectorStateSpace>(2);
  space->setBounds(0.0, 1.0);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  return planners::allocatePlanner(name, si);
}

std::vector<std::string> parameterNames(const std::string& name) {
  std::vector<std::string> names;
  probePlanner(name)->params().getParamNames(names);
  std::sort(names.begin(), names.end());
  return names;
}

bool isGraphPlanner(const std::string& name) {
  return dynamic_cast<const planners::GraphPlanner*>(probePlanner(name).get()) != nullptr;
}

bool isRegisteredPlanner(const std::string& name) {
  const auto names = planners::plannerNames();
  return std::find(names.begin(), names.end(), name) != names.end();
}

std::string join(const std::vector<std::string>& items, const std::string& separator) {
  std::string s;
  for (const auto& item : items) s += (s.empty() ? "" : separator) + item;
  return s;
}

}  // namespace posh::bench::detail
