// The robot's speed limit in the trajectory graph: an edge is feasible only if a robot moving at
// max_speed can follow it, checked here against the edges' own support-state displacements.
#include <gtest/gtest.h>

#include <limits>

#include "WideGraph.h"
#include "posh/graph/TrajectoryGraph.h"

namespace {

// No obstacles: every edge's feasibility is decided by its speed alone.
class FreeSpace final : public posh::distance::DistanceSource {
 public:
  void distances(const Eigen::Vector3d&, double, double,
                 std::vector<posh::distance::ObstacleDistance>& out) const override {
    out.clear();
  }
  double minDistance(const Eigen::Vector3d&, double,
                     posh::distance::ObstacleDistance*) const override {
    return std::numeric_limits<double>::infinity();
  }
  int dimension() const override { return 2; }
};

using posh::testing::wideGraph;
const Eigen::Vector4d& kStart = posh::testing::kWideStart;
const Eigen::Vector2d& kGoal = posh::testing::kWideGoal;

}  // namespace

TEST(TrajectoryGraphSpeedLimit, AnEdgeIsFeasibleExactlyWhenItsMeanSpeedIsWithinTheLimit) {
  FreeSpace free_space;
  const double max_speed = 2.5;  // [m/s]: chain edges pass, cross edges between the sides do not
  posh::graph::TrajectoryGraph g(wideGraph(max_speed), 2, &free_space);
  ASSERT_TRUE(g.build(kStart, kGoal, 0.0));
  g.updateBestPath();
  int fast = 0, slow = 0;
  const auto& edges = g.topology().edges();
  for (std::size_t e = 0; e < edges.size(); ++e) {
    if (!edges[e].alive) continue;
    const double speed =
        (g.state(edges[e].to).head(2) - g.state(edges[e].from).head(2)).norm() / 0.5;
    EXPECT_EQ(g.edgeFeasible(static_cast<int>(e)), speed <= max_speed)
        << "edge " << e << " at " << speed << " m/s";
    (speed <= max_speed ? slow : fast)++;
  }
  // Both kinds occur, so the check above tested both outcomes.
  EXPECT_GT(fast, 0);
  EXPECT_GT(slow, 0);
  EXPECT_TRUE(g.best().feasible);
  for (int e : g.best().edges) EXPECT_TRUE(g.edgeFeasible(e));
}

TEST(TrajectoryGraphSpeedLimit, AGoalOutOfReachInTheHorizonLeavesNoFeasiblePath) {
  FreeSpace free_space;
  // 10 m in 10 s needs 1 m/s at least.
  posh::graph::TrajectoryGraph slow(wideGraph(0.5), 2, &free_space);
  ASSERT_TRUE(slow.build(kStart, kGoal, 0.0));
  slow.optimize();
  EXPECT_FALSE(slow.updateBestPath().feasible);
  // Unlimited (0) and a fast robot: feasible.
  for (double max_speed : {0.0, 100.0}) {
    posh::graph::TrajectoryGraph g(wideGraph(max_speed), 2, &free_space);
    ASSERT_TRUE(g.build(kStart, kGoal, 0.0));
    g.optimize();
    EXPECT_TRUE(g.updateBestPath().feasible) << max_speed;
  }
}
