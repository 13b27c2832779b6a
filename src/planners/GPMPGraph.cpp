#include "posh/planners/GPMPGraph.h"

namespace posh::planners {

GPMPGraph::GPMPGraph(const ompl::base::SpaceInformationPtr& si) : GraphPlanner(si, "GPMPGraph") {}

void GPMPGraph::afterBestPath(graph::TrajectoryGraph& graph, bool first_of_graph) {
  // The whole graph competes once; from then on its winner is re-optimised alone.
  if (first_of_graph) graph.collapseToBest();
}

}  // namespace posh::planners
