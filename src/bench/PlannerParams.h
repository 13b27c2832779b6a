#pragma once
// Internal to the benchmark: checking planner names and parameters without a scene.

#include <map>
#include <string>
#include <vector>

#include <ompl/base/Planner.h>

namespace posh::bench::detail {

/// A planner of that name on a small 2D space (enough for its declared parameters).
/// @throws std::invalid_argument for an unknown name, listing the valid ones.
ompl::base::PlannerPtr probePlanner(const std::string& name);

/// The parameters `name` declares, sorted.
std::vector<std::string> parameterNames(const std::string& name);

bool isGraphPlanner(const std::string& name);
bool isRegisteredPlanner(const std::string& name);

std::string join(const std::vector<std::string>& items, const std::string& separator = ", ");

}  // namespace posh::bench::detail
