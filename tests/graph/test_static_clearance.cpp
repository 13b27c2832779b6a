// The best path's second admission (graph::bestPath, docs/design.md §4 "Best path"): an edge is
// clear of static obstacles only when the pieces between its check points are, so an edge over
// the speed limit that jumps a thin wall between two of its check points is not, while the
// chains beside the wall are; a wall that moves (a prediction) leaves every edge clear.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "WideGraph.h"
#include "posh/graph/TrajectoryGraph.h"

namespace {

// A wall parallel to the x axis at y = 0.8 m, |x| <= 3 m, 0.04 m thick, exact distances,
// declared static or not. Off the axis, so that the symmetric cross edges' middle check point
// (on the axis) is not the one that finds it.
class ThinWall final : public posh::distance::DistanceSource {
 public:
  explicit ThinWall(bool fixed) : fixed_(fixed) {}
  void distances(const Eigen::Vector3d& p, double cutoff, double,
                 std::vector<posh::distance::ObstacleDistance>& out) const override {
    out.clear();
    posh::distance::ObstacleDistance d;
    d.obstacle = 0;
    d.distance = distance(p, &d.gradient);
    if (d.distance < cutoff) out.push_back(d);
  }
  double minDistance(const Eigen::Vector3d& p, double,
                     posh::distance::ObstacleDistance* nearest) const override {
    Eigen::Vector3d g;
    const double d = distance(p, &g);
    if (nearest) {
      nearest->obstacle = 0;
      nearest->distance = d;
      nearest->gradient = g;
    }
    return d;
  }
  bool isStatic(std::size_t obstacle) const override { return fixed_ && obstacle == 0; }
  bool hasStaticObstacles() const override { return fixed_; }
  int dimension() const override { return 2; }

 private:
  // Signed distance to the box [-3, 3] x [0.78, 0.82].
  static double distance(const Eigen::Vector3d& point, Eigen::Vector3d* gradient) {
    const Eigen::Vector2d half(3.0, 0.02);
    const Eigen::Vector3d p = point - Eigen::Vector3d(0.0, 0.8, 0.0);
    const Eigen::Vector2d q = p.head<2>().cwiseAbs() - half;
    const Eigen::Vector2d outside = q.cwiseMax(0.0);
    Eigen::Vector2d g = Eigen::Vector2d::Zero();
    double d;
    if (outside.norm() > 0) {
      d = outside.norm();
      g = outside / d;
    } else {
      d = std::max(q.x(), q.y());
      (q.x() > q.y() ? g.x() : g.y()) = 1.0;
    }
    g = g.cwiseProduct(Eigen::Vector2d(p.x() < 0 ? -1.0 : 1.0, p.y() < 0 ? -1.0 : 1.0));
    *gradient = Eigen::Vector3d(g.x(), g.y(), 0.0);
    return d;
  }
  bool fixed_;
};

// The wide two-chain graph (WideGraph.h) with a 2.5 m/s limit: a cross edge spans metres
// across the wall in one dt, over the limit, and its check points, about 1.7 m apart, lie off
// the wall.
posh::graph::TrajectoryGraphSettings wideGraph() {
  return posh::testing::wideGraph(2.5);
}
const Eigen::Vector4d& kStart = posh::testing::kWideStart;
const Eigen::Vector2d& kGoal = posh::testing::kWideGoal;

}  // namespace

TEST(StaticClearance, AnEdgeJumpingAThinWallIsNotClearOfItTheChainsBesideItAre) {
  const ThinWall wall(true);
  posh::graph::TrajectoryGraph g(wideGraph(), 2, &wall);
  ASSERT_TRUE(g.build(kStart, kGoal, 0.0));  // initial half-ellipses, not optimised
  g.updateBestPath();
  int jumps = 0, beside = 0;
  const auto& edges = g.topology().edges();
  for (std::size_t e = 0; e < edges.size(); ++e) {
    if (!edges[e].alive) continue;
    const Eigen::Vector2d a = g.state(edges[e].from).head(2), b = g.state(edges[e].to).head(2);
    const int id = static_cast<int>(e);
    if (edges[e].cross && (a.y() - 0.8) * (b.y() - 0.8) < 0 && std::abs(a.x()) < 2.5 &&
        std::abs(b.x()) < 2.5) {
      // Across the wall where it is: neither feasible nor clear, whatever its check points see.
      EXPECT_FALSE(g.edgeFeasible(id)) << "edge " << e;
      EXPECT_FALSE(g.edgeClearOfStatic(id))
          << "edge " << e << " from " << a.transpose() << " to " << b.transpose();
      ++jumps;
    } else if (!edges[e].cross && std::min(std::abs(a.y() - 0.8), std::abs(b.y() - 0.8)) > 1.0) {
      EXPECT_TRUE(g.edgeClearOfStatic(id)) << "edge " << e;
      ++beside;
    }
  }
  EXPECT_GT(jumps, 5);
  EXPECT_GT(beside, 10);
  // The same wall as a prediction (not static): nothing is proven to hit it, every edge clear.
  const ThinWall moving(false);
  posh::graph::TrajectoryGraph h(wideGraph(), 2, &moving);
  ASSERT_TRUE(h.build(kStart, kGoal, 0.0));
  h.updateBestPath();
  for (std::size_t e = 0; e < edges.size(); ++e) {
    if (h.topology().edge(static_cast<int>(e)).alive) {
      EXPECT_TRUE(h.edgeClearOfStatic(static_cast<int>(e)));
    }
  }
}
