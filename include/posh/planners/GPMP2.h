#pragma once
/// @file
/// GPMP2 (Mukadam et al.) as a graph planner (docs/design.md §4): one chain from start to goal
/// (the straight line), re-optimised every step. It declares no parameter of several chains.

#include "posh/planners/GraphPlanner.h"

namespace posh::planners {

class GPMP2 final : public GraphPlanner {
 public:
  explicit GPMP2(const ompl::base::SpaceInformationPtr& si);
};

}  // namespace posh::planners
