#pragma once
/// @file
/// Planners by name, for apps, the CLI and the benchmark: POSH, GPMP2, GPMPGraph, and OMPL's
/// RRTXstatic, RRTstar, RRTConnect, BITstar, InformedRRTstar, PRMstar.

#include <map>
#include <string>
#include <vector>

#include <ompl/base/Planner.h>

namespace posh::planners {

/// Every name allocatePlanner() accepts.
std::vector<std::string> plannerNames();

/// A new planner of that name on `si`. @throws std::invalid_argument for an unknown name, listing
/// the valid ones.
ompl::base::PlannerPtr allocatePlanner(const std::string& name,
                                       const ompl::base::SpaceInformationPtr& si);

/// The same as an OMPL PlannerAllocator (e.g. for SimpleSetup::setPlannerAllocator or
/// ompl::tools::Benchmark). The name is checked now.
ompl::base::PlannerAllocator plannerAllocator(const std::string& name);

/// Sets declared parameters from strings. @throws std::invalid_argument naming an unknown
/// parameter (listing the planner's parameters) or a value the planner rejects.
void applyParameters(ompl::base::Planner& planner,
                     const std::map<std::string, std::string>& parameters);

/// "name1, name2, ..." of a planner's declared parameters with their current values.
std::string describeParameters(const ompl::base::Planner& planner);

}  // namespace posh::planners
