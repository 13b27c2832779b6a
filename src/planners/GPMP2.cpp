#include "posh/planners/GPMP2.h"

namespace posh::planners {

// One chain: graph::defaultPlannerSettings gives a kind without kSeveralChains chains = 1, and
// the `chains` parameter is not declared, so nothing can change it.
GPMP2::GPMP2(const ompl::base::SpaceInformationPtr& si) : GraphPlanner(si, "GPMP2") {}

}  // namespace posh::planners
