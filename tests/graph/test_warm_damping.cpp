// Warm damping of replans (TrajectoryGraphSettings::warm_damping, TrajectoryGraph::optimize): a
// replan's LM starts at the damping the previous optimisation converged with, the first
// optimisation after build() at lm.lambda_initial. Off by default.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "posh/graph/TrajectoryGraph.h"

namespace {

// One static disc of radius 3 at the origin, exact signed distance.
class Disc final : public posh::distance::DistanceSource {
 public:
  void distances(const Eigen::Vector3d& p, double cutoff, double,
                 std::vector<posh::distance::ObstacleDistance>& out) const override {
    out.clear();
    posh::distance::ObstacleDistance d;
    if (nearest(p, d) < cutoff) out.push_back(d);
  }
  double minDistance(const Eigen::Vector3d& p, double,
                     posh::distance::ObstacleDistance* hit) const override {
    posh::distance::ObstacleDistance d;
    const double m = nearest(p, d);
    if (hit) *hit = d;
    return m;
  }
  int dimension() const override { return 2; }

 private:
  static double nearest(const Eigen::Vector3d& p, posh::distance::ObstacleDistance& d) {
    const Eigen::Vector3d q(p.x(), p.y(), 0.0);
    const double r = q.norm();
    d.obstacle = 0;
    d.distance = r - 3.0;
    d.gradient = r > 1e-12 ? Eigen::Vector3d(q / r) : Eigen::Vector3d::UnitX();
    return d.distance;
  }
};

// One chain from (-8, 0.3) to (8, 0) through the disc: the hinges are active, so LM ends at a
// damping above its initial one.
posh::graph::TrajectoryGraphSettings settings() {
  posh::graph::TrajectoryGraphSettings s;
  s.chains = 1;
  s.support_states = 20;
  s.dt = 0.5;
  s.robot_radius = 0.5;
  s.safety_distance = 0.5;
  s.keep_classes = false;
  s.warm_damping = true;
  // A low floor (lm_lambda_initial sets both), so that the converged damping is above it.
  s.lm.lambda_initial = s.lm.lambda_min = 1e-9;
  return s;
}

const Eigen::Vector4d kStart(-8, 0.3, 0, 0);
const Eigen::Vector2d kGoal(8, 0);

}  // namespace

TEST(TrajectoryGraphWarmDamping, AReplanStartsAtTheDampingTheLastOptimisationConvergedWith) {
  Disc disc;
  const auto s = settings();
  posh::graph::TrajectoryGraph g(s, 2, &disc);
  ASSERT_TRUE(g.build(kStart, kGoal, 0.0));
  const auto first = g.optimize();
  EXPECT_DOUBLE_EQ(first.initial_lambda, s.lm.lambda_initial);
  ASSERT_TRUE(first.converged()) << first.report();
  // Otherwise the next check could not tell warm from cold.
  ASSERT_GT(first.final_lambda, s.lm.lambda_initial) << first.report();

  g.updateBestPath();
  g.commit(g.state(g.best().nodes[1]), s.dt);
  const auto replan = g.optimize();
  EXPECT_DOUBLE_EQ(replan.initial_lambda, std::min(first.final_lambda, 1.0));

  // A rebuilt graph is a new problem: back to lm.lambda_initial.
  ASSERT_TRUE(g.build(kStart, kGoal, 0.0));
  EXPECT_DOUBLE_EQ(g.optimize().initial_lambda, s.lm.lambda_initial);
}

TEST(TrajectoryGraphWarmDamping, AnOptimisationThatDidNotConvergeLeavesTheNextOneCold) {
  Disc disc;
  auto s = settings();
  s.lm.max_iterations = 1;  // stops with max_iterations, not converged
  posh::graph::TrajectoryGraph g(s, 2, &disc);
  ASSERT_TRUE(g.build(kStart, kGoal, 0.0));
  const auto first = g.optimize();
  ASSERT_FALSE(first.converged()) << first.report();
  EXPECT_DOUBLE_EQ(g.optimize().initial_lambda, s.lm.lambda_initial);
}

TEST(TrajectoryGraphWarmDamping, OffEveryOptimisationStartsAtTheInitialDamping) {
  Disc disc;
  auto s = settings();
  s.warm_damping = false;
  EXPECT_FALSE(posh::graph::TrajectoryGraphSettings{}.warm_damping);
  posh::graph::TrajectoryGraph g(s, 2, &disc);
  ASSERT_TRUE(g.build(kStart, kGoal, 0.0));
  const auto first = g.optimize();
  ASSERT_GT(first.final_lambda, s.lm.lambda_initial);
  g.updateBestPath();
  g.commit(g.state(g.best().nodes[1]), s.dt);
  EXPECT_DOUBLE_EQ(g.optimize().initial_lambda, s.lm.lambda_initial);
}
