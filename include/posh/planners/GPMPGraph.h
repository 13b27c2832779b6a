#pragma once
/// @file
/// GPMP-GRAPH (Huang et al.) as the paper runs it online (docs/design.md §4): the full graph of
/// N_I chains is optimised at the first solve, then only its best path is kept and re-optimised
/// every step, as GPMP2 would. It declares no class-keeping parameter: its graph is one path.

#include "posh/planners/GraphPlanner.h"

namespace posh::planners {

class GPMPGraph final : public GraphPlanner {
 public:
  explicit GPMPGraph(const ompl::base::SpaceInformationPtr& si);

 protected:
  void afterBestPath(graph::TrajectoryGraph& graph, bool first_of_graph) override;
};

}  // namespace posh::planners
