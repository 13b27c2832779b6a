#pragma once
/// @file
/// POSH, the paper's planner (docs/design.md §4): the graph of N_I chains is kept online; each
/// committed step prunes it and, in 2D with `keep_classes`, grows chains from the robot in the
/// homotopy classes the pruning lost, so the robot can switch class.

#include "posh/planners/GraphPlanner.h"

namespace posh::planners {

class POSH final : public GraphPlanner {
 public:
  explicit POSH(const ompl::base::SpaceInformationPtr& si);

 protected:
  void afterCommit(graph::TrajectoryGraph& graph, graph::ClassKeeper& keeper,
                   bool committed) override;
};

}  // namespace posh::planners
