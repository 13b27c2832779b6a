// Hysteresis on the best path's homotopy class (TrajectoryGraphSettings::switch_margin): on a
// scene where two classes cost nearly the same and the cheaper one alternates step to step
// (a disc that jitters sideways between the chains), the best path flips class with margin 0
// and holds its class with a margin larger than the jitter's cost difference; a class that
// becomes much cheaper still wins.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "posh/graph/TrajectoryGraph.h"

using posh::graph::GraphPath;
using posh::graph::TrajectoryGraph;
using posh::graph::TrajectoryGraphSettings;

namespace {

constexpr double kDiscY = 10.0;  // the disc's centre line [m]
constexpr double kRadius = 1.0;  // [m]

// A disc of radius 1 at (x(t), 10): x(t) = offset(round(t)), read at the graph's time (the
// paper's frozen view). The side the disc leans away from is the cheaper one.
class JitteringDisc final : public posh::distance::DistanceSource {
 public:
  explicit JitteringDisc(std::vector<double> offsets) : offsets_(std::move(offsets)) {}
  Eigen::Vector3d centre(double t) const {
    const auto k = static_cast<std::size_t>(std::max(0.0, std::round(t)));
    return {offsets_[std::min(k, offsets_.size() - 1)], kDiscY, 0.0};
  }
  void distances(const Eigen::Vector3d& p, double cutoff, double t,
                 std::vector<posh::distance::ObstacleDistance>& out) const override {
    out.clear();
    posh::distance::ObstacleDistance d;
    if (minDistance(p, t, &d) < cutoff) out.push_back(d);
  }
  double minDistance(const Eigen::Vector3d& p, double t,
                     posh::distance::ObstacleDistance* nearest) const override {
    Eigen::Vector3d q = p - centre(t);
    q.z() = 0;
    const double r = q.norm();
    if (nearest) {
      nearest->obstacle = 0;
      nearest->distance = r - kRadius;
      nearest->gradient = r > 1e-12 ? Eigen::Vector3d(q / r) : Eigen::Vector3d::UnitX();
    }
    return r - kRadius;
  }
  bool obstacleDiscs(double t, std::vector<posh::distance::ObstacleDisc>& out) const override {
    out.assign(1, {centre(t), kRadius});
    return true;
  }
  int dimension() const override { return 2; }

 private:
  std::vector<double> offsets_;
};

TrajectoryGraphSettings settings(double margin) {
  TrajectoryGraphSettings s;
  s.chains = 2;
  s.interconnect_ratio = 1.0;
  s.support_states = 20;
  s.dt = 1.0;
  s.robot_radius = 0.2;
  s.safety_distance = 0.8;
  s.keep_classes = false;
  s.switch_margin = margin;
  return s;
}

// Side of the disc the best path passes: the sign of its x where it crosses the disc's line.
int side(const TrajectoryGraph& g, const GraphPath& best) {
  for (int n : best.nodes) {
    const Eigen::VectorXd x = g.state(n);
    if (x[1] >= kDiscY) return x[0] < 0.0 ? -1 : 1;
  }
  return 0;
}

struct Episode {
  std::vector<int> sides;  // per planning step, -1 left / +1 right
  int flips = 0;
  int held = 0;  // steps where the hysteresis kept the class
};

// Builds, then commits `steps` steps along the best path, optimising and extracting it each step.
Episode run(double margin, const std::vector<double>& offsets, int steps) {
  const JitteringDisc disc(offsets);
  TrajectoryGraph g(settings(margin), 2, &disc);
  const std::vector<std::vector<Eigen::VectorXd>> seeds = {
      {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(0.0, 6.0), Eigen::Vector2d(-2.0, kDiscY),
       Eigen::Vector2d(0.0, 14.0), Eigen::Vector2d(0.0, 20.0)},
      {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(0.0, 6.0), Eigen::Vector2d(2.0, kDiscY),
       Eigen::Vector2d(0.0, 14.0), Eigen::Vector2d(0.0, 20.0)}};
  EXPECT_TRUE(g.build(Eigen::Vector4d(0, 0, 0, 0), Eigen::Vector2d(0.0, 20.0), 0.0, &seeds));
  Episode r;
  for (int k = 0; k <= steps; ++k) {
    if (k > 0) g.commit(g.state(g.best().nodes[1]), static_cast<double>(k));
    g.optimize();
    const GraphPath& best = g.updateBestPath();
    EXPECT_TRUE(best.feasible) << "step " << k;
    r.sides.push_back(side(g, best));
    if (k > 0 && r.sides[k] != r.sides[k - 1]) ++r.flips;
    r.held += g.lastSwitchHeld() ? 1 : 0;
  }
  return r;
}

std::vector<double> alternating(double amplitude, int n) {
  std::vector<double> offsets;
  for (int k = 0; k < n; ++k) offsets.push_back(k % 2 == 0 ? amplitude : -amplitude);
  return offsets;
}

TEST(ClassHysteresis, WithoutAMarginTheBestPathFlipsWithTheJitter) {
  const Episode r = run(0.0, alternating(1.0, 30), 6);
  // Every step the other side is cheaper.
  EXPECT_GE(r.flips, 4);
  EXPECT_EQ(r.held, 0);
}

TEST(ClassHysteresis, AMarginHoldsTheCommittedClass) {
  const Episode r = run(0.3, alternating(1.0, 30), 5);
  EXPECT_EQ(r.flips, 0);
  EXPECT_GE(r.held, 3);  // the hysteresis, not chance, kept it
}

TEST(ClassHysteresis, TheClassFollowsAnObstacleThatMovesForGood) {
  // The disc leans right (left cheaper) at t = 0, then moves onto the left side for good: the
  // margin does not keep the robot on a side that is no longer there.
  std::vector<double> offsets(30, -2.5);
  offsets[0] = 1.0;
  const Episode r = run(0.1, offsets, 4);
  ASSERT_EQ(r.sides.front(), -1);
  EXPECT_EQ(r.sides.back(), 1);
}

}  // namespace
