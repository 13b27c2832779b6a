// Cancellation hooks of TrajectoryGraph: a build or a best-path update that is asked to stop
// leaves the graph in a defined state (unbuilt / best path unchanged) instead of finishing.
#include <gtest/gtest.h>

#include "posh/graph/TrajectoryGraph.h"

namespace {

// One disc of radius 1 at the origin.
class Disc final : public posh::distance::DistanceSource {
 public:
  void distances(const Eigen::Vector3d& p, double cutoff, double t,
                 std::vector<posh::distance::ObstacleDistance>& out) const override {
    out.clear();
    posh::distance::ObstacleDistance d;
    if (minDistance(p, t, &d) < cutoff) out.push_back(d);
  }
  double minDistance(const Eigen::Vector3d& p, double,
                     posh::distance::ObstacleDistance* nearest) const override {
    Eigen::Vector3d q = p;
    q.z() = 0;
    const double r = q.norm();
    if (nearest) {
      nearest->obstacle = 0;
      nearest->distance = r - 1.0;
      nearest->gradient = r > 1e-12 ? Eigen::Vector3d(q / r) : Eigen::Vector3d::UnitX();
    }
    return r - 1.0;
  }
  int dimension() const override { return 2; }
};

posh::graph::TrajectoryGraphSettings settings() {
  posh::graph::TrajectoryGraphSettings s;
  s.chains = 4;
  s.support_states = 40;
  s.robot_radius = 0.2;
  return s;
}

}  // namespace

TEST(TrajectoryGraphCancellation, ACancelledBuildLeavesTheGraphUnbuilt) {
  Disc disc;
  posh::graph::TrajectoryGraph g(settings(), 2, &disc);
  const Eigen::Vector4d start(-5, 0.1, 0, 0);
  const Eigen::Vector2d goal(5, -0.1);
  int polls = 0;
  EXPECT_FALSE(g.build(start, goal, 0.0, nullptr, [&polls] { return ++polls >= 2; }));
  EXPECT_FALSE(g.built());
  EXPECT_EQ(polls, 2);  // stopped at the second poll, not at the end
  EXPECT_TRUE(g.build(start, goal, 0.0, nullptr, [] { return false; }));
  EXPECT_TRUE(g.built());
}

TEST(TrajectoryGraphCancellation, AStoppedBestPathUpdateKeepsThePreviousBest) {
  Disc disc;
  posh::graph::TrajectoryGraph g(settings(), 2, &disc);
  ASSERT_TRUE(g.build(Eigen::Vector4d(-5, 0.1, 0, 0), Eigen::Vector2d(5, -0.1), 0.0));
  EXPECT_EQ(g.updateBestPath([] { return true; }), nullptr);
  EXPECT_TRUE(g.best().nodes.empty());
  g.optimize();
  const posh::graph::GraphPath* best = g.updateBestPath([] { return false; });
  ASSERT_NE(best, nullptr);
  EXPECT_FALSE(best->nodes.empty());
  const auto nodes = best->nodes;
  EXPECT_EQ(g.updateBestPath([] { return true; }), nullptr);
  EXPECT_EQ(g.best().nodes, nodes);
}
