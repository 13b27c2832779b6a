// The OMPL bridge: validity checker, clearance and the time-aware motion validator, used by
// OMPL's own planners through SimpleSetup on static and dynamic scenes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include <ompl/base/ScopedState.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTXstatic.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include "posh/ompl_bridge/OmplScene.h"
#include "posh/scene/SceneLoader.h"

namespace ob = ompl::base;
namespace og = ompl::geometric;
using posh::scene::DynamicScene;
using posh::scene::Scene;
using posh::scene::Vec3;

namespace {

std::shared_ptr<DynamicScene> loadDynamic(const std::string& name) {
  auto s = std::make_shared<const Scene>(
      posh::scene::loadScene(std::string(POSH_SOURCE_DIR) + "/scenes/" + name + ".yaml"));
  return std::make_shared<DynamicScene>(s);
}

// One static obstacle: a circle of radius 2 at (5, 5) in a 10 x 10 workspace, robot radius 0.5.
Scene discScene() {
  Scene s;
  s.name = "disc";
  s.workspace.dimension = 2;
  s.workspace.upper = Vec3(10, 10, 0);
  s.robot.radius = 0.5;
  s.start = Vec3(1, 1, 0);
  s.goal = Vec3(9, 9, 0);
  s.horizon.duration = 10;
  s.horizon.dt = 0.5;
  posh::scene::Obstacle o;
  o.name = "disc";
  o.shape.kind = posh::scene::ShapeKind::Circle;
  o.shape.radius = 2.0;
  o.center = Vec3(5, 5, 0);
  s.obstacles.push_back(o);
  return s;
}

// Independent check of a path: every segment, traversed at the robot's maximum speed from the
// scene's current time, sampled every millisecond, keeps the robot out of every obstacle (up to
// the validator's 1e-3 m tolerance).
void expectPathValid(const og::PathGeometric& path, const DynamicScene& dyn) {
  posh::scene::SceneDistanceOptions brute_force;
  brute_force.use_broadphase = false;
  posh::scene::SceneDistance distance(dyn, brute_force);
  const Scene& s = dyn.scene();
  const int d = s.dimension();
  ASSERT_GE(path.getStateCount(), 2u);
  for (std::size_t i = 0; i + 1 < path.getStateCount(); ++i) {
    const Vec3 a = posh::ompl_bridge::toPosition(path.getState(i), d);
    const Vec3 b = posh::ompl_bridge::toPosition(path.getState(i + 1), d);
    ASSERT_TRUE(s.workspace.contains(a));
    const double duration = (b - a).norm() / s.robot.max_speed;
    const int samples = std::max(2, static_cast<int>(duration / 1e-3));
    for (int k = 0; k <= samples; ++k) {
      const double f = static_cast<double>(k) / samples;
      const Vec3 p = a + f * (b - a);
      const double clearance = distance.minDistance(p, dyn.time() + f * duration) - s.robot.radius;
      ASSERT_GE(clearance, -2e-3) << "segment " << i << " at fraction " << f;
    }
  }
}

og::PathGeometric solveWith(const std::shared_ptr<DynamicScene>& dyn, const ob::PlannerPtr& planner,
                            double seconds) {
  const ob::SpaceInformationPtr& si = planner->getSpaceInformation();
  og::SimpleSetup ss(si);
  const Scene& s = dyn->scene();
  ob::ScopedState<> start(si), goal(si);
  posh::ompl_bridge::fromPosition(s.start, s.dimension(), start.get());
  posh::ompl_bridge::fromPosition(s.goal, s.dimension(), goal.get());
  ss.setStartAndGoalStates(start, goal, 0.05);
  ss.setPlanner(planner);
  const ob::PlannerStatus status = ss.solve(seconds);
  EXPECT_EQ(status, ob::PlannerStatus::EXACT_SOLUTION) << planner->getName();
  if (!ss.haveExactSolutionPath()) return og::PathGeometric(si);
  return ss.getSolutionPath();
}

class OmplBridge : public ::testing::Test {
 protected:
  void SetUp() override {
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    // OMPL's seed can be set once per process, before any sampling.
    static const bool seeded = (ompl::RNG::setSeed(42), true);
    (void)seeded;
  }
};

}  // namespace

TEST_F(OmplBridge, StateSpaceBoundsComeFromTheWorkspace) {
  auto dyn = loadDynamic("multi_obstacle");
  auto space = posh::ompl_bridge::makeStateSpace(dyn->scene());
  EXPECT_EQ(space->getDimension(), 2u);
  EXPECT_DOUBLE_EQ(space->getBounds().low[0], -20);
  EXPECT_DOUBLE_EQ(space->getBounds().high[1], 20);
  auto dyn3 = loadDynamic("pillars_3d");
  EXPECT_EQ(posh::ompl_bridge::makeStateSpace(dyn3->scene())->getDimension(), 3u);
}

TEST_F(OmplBridge, ClearanceIsExactAndValidityFollowsIt) {
  auto dyn = std::make_shared<DynamicScene>(std::make_shared<const Scene>(discScene()));
  auto si = posh::ompl_bridge::makeSpaceInformation(dyn);
  const auto* checker = dynamic_cast<const posh::ompl_bridge::SceneValidityChecker*>(
      si->getStateValidityChecker().get());
  ASSERT_NE(checker, nullptr);
  EXPECT_EQ(checker->getSpecs().clearanceComputationType, ob::StateValidityCheckerSpecs::EXACT);
  ob::ScopedState<> st(si);
  for (double x = 0.25; x < 10; x += 0.37) {
    for (double y = 0.25; y < 10; y += 0.41) {
      st[0] = x;
      st[1] = y;
      const double expected = std::hypot(x - 5, y - 5) - 2.0 - 0.5;
      EXPECT_NEAR(checker->clearance(st.get()), expected, 1e-9);
      double dist = 0;
      EXPECT_EQ(checker->isValid(st.get(), dist), expected >= 0) << x << ", " << y;
      EXPECT_NEAR(dist, expected, 1e-9);
    }
  }
  st[0] = -0.1;  // outside the workspace
  st[1] = 1.0;
  EXPECT_FALSE(checker->isValid(st.get()));
}

TEST_F(OmplBridge, MotionValidatorSeesObstaclesThatMoveDuringTheSegment) {
  // A disc of radius 1 patrols y = 5 along x in [1, 9] at 2 m/s, starting at x = 1 moving +x.
  // The robot (speed 2 m/s) goes from (5, 1) to (5, 9): it crosses y = 5 at t0 + 2 s.
  Scene s = discScene();
  s.robot.max_speed = 2.0;
  auto& o = s.obstacles[0];
  o.shape.radius = 1.0;
  o.center = Vec3(1, 5, 0);
  o.motion.kind = posh::scene::MotionKind::Bounce;
  o.motion.velocity = Vec3(2, 0, 0);
  o.motion.lower = Vec3(1, 5, 0);
  o.motion.upper = Vec3(9, 5, 0);
  auto dyn = std::make_shared<DynamicScene>(std::make_shared<const Scene>(s));
  auto si = posh::ompl_bridge::makeSpaceInformation(dyn);
  ob::ScopedState<> a(si), b(si);
  a[0] = 5;
  a[1] = 1;
  b[0] = 5;
  b[1] = 9;
  // At t0 = 0 the disc reaches x = 5 exactly when the robot crosses y = 5.
  EXPECT_TRUE(si->isValid(a.get()));
  EXPECT_TRUE(si->isValid(b.get()));
  EXPECT_FALSE(si->checkMotion(a.get(), b.get()));
  std::pair<ob::State*, double> last(si->allocState(), -1.0);
  EXPECT_FALSE(si->getMotionValidator()->checkMotion(a.get(), b.get(), last));
  EXPECT_GT(last.second, 0.2);
  EXPECT_LT(last.second, 0.5);
  EXPECT_TRUE(si->isValid(last.first));
  si->freeState(last.first);
  // Starting at t0 = 2 s the disc is at x = 5 moving to x = 9 and back (period 8 s); the robot
  // crosses y = 5 at t = 4 s when the disc is at x = 9. Closest approach 2.83 m: clear.
  dyn->advance(2.0);
  EXPECT_TRUE(si->checkMotion(a.get(), b.get()));
}

TEST_F(OmplBridge, RRTConnectAndRRTXstaticSolveAStaticScene) {
  auto dyn = loadDynamic("multi_obstacle");
  auto si = posh::ompl_bridge::makeSpaceInformation(dyn);
  for (const ob::PlannerPtr& planner : {ob::PlannerPtr(std::make_shared<og::RRTConnect>(si)),
                                        ob::PlannerPtr(std::make_shared<og::RRTXstatic>(si))}) {
    const og::PathGeometric path = solveWith(dyn, planner, 1.0);
    expectPathValid(path, *dyn);
  }
}

TEST_F(OmplBridge, RRTConnectAndRRTXstaticSolveADynamicScene) {
  auto dyn = loadDynamic("narrow_passage");
  auto si = posh::ompl_bridge::makeSpaceInformation(dyn);
  for (double t : {0.0, 3.0}) {
    if (t > dyn->time()) dyn->advance(t - dyn->time());
    for (const ob::PlannerPtr& planner : {ob::PlannerPtr(std::make_shared<og::RRTConnect>(si)),
                                          ob::PlannerPtr(std::make_shared<og::RRTXstatic>(si))}) {
      const og::PathGeometric path = solveWith(dyn, planner, 1.0);
      expectPathValid(path, *dyn);
    }
  }
}

// The polyline check of the motion validator shares distance queries across segments; it must
// accept only segments that checkMotion accepts, and on random walks through static, moving and
// map scenes (at several scene times) stop where checkMotion first fails, or earlier.
TEST_F(OmplBridge, ValidSegmentsAcceptsOnlyWhatCheckMotionAccepts) {
  std::mt19937 rng(7);
  int polylines = 0, agreed = 0, all_valid = 0, some_invalid = 0;
  for (const char* name :
       {"multi_obstacle", "forest_01", "narrow_passage", "building", "pillars_3d"}) {
    auto dyn = loadDynamic(name);
    auto si = posh::ompl_bridge::makeSpaceInformation(dyn);
    const auto* mv = dynamic_cast<const posh::ompl_bridge::SceneMotionValidator*>(
        si->getMotionValidator().get());
    ASSERT_NE(mv, nullptr);
    const Scene& s = dyn->scene();
    const int d = s.dimension();
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (double t : {0.0, 1.5, 4.0}) {
      dyn->reset();
      if (t > 0) dyn->advance(t);
      for (int trial = 0; trial < 40; ++trial) {
        // A random walk of 30 steps of 0.02 .. 1.5 m, clamped to the workspace.
        std::vector<Vec3> points;
        Vec3 p = Vec3::Zero();
        for (int k = 0; k < d; ++k) {
          p[k] = s.workspace.lower[k] + unit(rng) * (s.workspace.upper[k] - s.workspace.lower[k]);
        }
        Vec3 dir = Vec3::Zero();
        for (int k = 0; k < d; ++k) dir[k] = unit(rng) - 0.5;
        for (int step = 0; step < 30; ++step) {
          points.push_back(p);
          for (int k = 0; k < d; ++k) dir[k] += 0.6 * (unit(rng) - 0.5);
          dir.normalize();
          p += (0.02 + 1.48 * unit(rng) * unit(rng)) * dir;
          for (int k = 0; k < d; ++k) {
            p[k] = std::clamp(p[k], s.workspace.lower[k], s.workspace.upper[k]);
          }
        }
        const std::size_t certified = mv->validSegments(points, dyn->time());
        ASSERT_LE(certified, points.size() - 1);
        ob::ScopedState<> a(si), b(si);
        std::size_t first_failure = points.size() - 1;
        for (std::size_t i = 0; i + 1 < points.size(); ++i) {
          posh::ompl_bridge::fromPosition(points[i], d, a.get());
          posh::ompl_bridge::fromPosition(points[i + 1], d, b.get());
          if (!si->checkMotion(a.get(), b.get())) {
            first_failure = i;
            break;
          }
        }
        EXPECT_LE(certified, first_failure) << name << " t=" << t << " trial " << trial;
        ++polylines;
        agreed += certified == first_failure ? 1 : 0;
        all_valid += first_failure == points.size() - 1 ? 1 : 0;
        some_invalid += first_failure < points.size() - 1 ? 1 : 0;
      }
    }
  }
  // Both outcomes occur, and the shared queries lose (almost) nothing against checkMotion.
  EXPECT_GT(all_valid, 10);
  EXPECT_GT(some_invalid, 10);
  EXPECT_GE(agreed, polylines * 95 / 100) << agreed << " of " << polylines;
}

TEST_F(OmplBridge, ValidSegmentsStopsWhenAskedAndHandlesShortPolylines) {
  auto dyn = std::make_shared<DynamicScene>(std::make_shared<const Scene>(discScene()));
  auto si = posh::ompl_bridge::makeSpaceInformation(dyn);
  const auto* mv =
      dynamic_cast<const posh::ompl_bridge::SceneMotionValidator*>(si->getMotionValidator().get());
  ASSERT_NE(mv, nullptr);
  EXPECT_EQ(mv->validSegments({}, 0.0), 0u);
  EXPECT_EQ(mv->validSegments({Vec3(1, 1, 0)}, 0.0), 0u);
  // Along the bottom edge, clear of the disc: all 9 segments.
  std::vector<Vec3> edge;
  for (int k = 0; k <= 9; ++k) edge.emplace_back(0.5 + k, 1.0, 0.0);
  EXPECT_EQ(mv->validSegments(edge, 0.0), 9u);
  int polls = 0;
  EXPECT_EQ(mv->validSegments(edge, 0.0, [&polls] { return ++polls > 4; }), 4u);
  // Through the disc along y = 5: the robot touches it at x = 2.5 (clearance 0, which
  // checkMotion accepts, so the near-contact segment 1 goes through its samples), and segment 2
  // enters it.
  std::vector<Vec3> through;
  for (int k = 0; k <= 9; ++k) through.emplace_back(0.5 + k, 5.0, 0.0);
  EXPECT_EQ(mv->validSegments(through, 0.0), 2u);
}
