#include "posh/planners/POSH.h"

namespace posh::planners {

POSH::POSH(const ompl::base::SpaceInformationPtr& si) : GraphPlanner(si, "POSH") {}

void POSH::afterCommit(graph::TrajectoryGraph& graph, graph::ClassKeeper& keeper, bool committed) {
  // After a step, chains in lost classes are grown back (when keep_classes is on); at a build
  // the chains are only counted.
  keeper.update(graph, committed);
}

}  // namespace posh::planners
