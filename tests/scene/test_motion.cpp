// Motion models of DynamicScene: closed forms against brute-force simulation, waypoint timing,
// random-acceleration determinism and bounds, prediction and time handling.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <thread>
#include <vector>

#include "posh/scene/DynamicScene.h"
#include "posh/scene/SceneLoader.h"
#include "scene/scene_test_data.h"

namespace posh::scene {
namespace {

Scene baseScene(int dimension = 2) {
  Scene s;
  s.name = "motion";
  s.workspace.dimension = dimension;
  s.workspace.lower = Vec3::Zero();
  s.workspace.upper = dimension == 2 ? Vec3(4, 3, 0) : Vec3(4, 3, 2);
  s.start = Vec3(0.1, 0.1, dimension == 2 ? 0 : 0.1);
  s.goal = Vec3(3.9, 2.9, dimension == 2 ? 0 : 1.9);
  s.horizon.duration = 10.0;
  s.horizon.dt = 0.5;
  s.seed = 11;
  return s;
}

Obstacle circle(const Vec3& center) {
  Obstacle o;
  o.name = "disc";
  o.shape.kind = ShapeKind::Circle;
  o.shape.radius = 0.2;
  o.center = center;
  return o;
}

// Several random walkers in a small box, so that reflections happen often.
std::shared_ptr<const Scene> randomScene(int dimension, std::uint64_t seed = 11) {
  Scene s = baseScene(dimension);
  s.seed = seed;
  for (int i = 0; i < 4; ++i) {
    Obstacle o = circle(dimension == 2 ? Vec3(0.5 + i, 1.5, 0) : Vec3(0.5 + i, 1.5, 1.0));
    if (dimension == 3) o.shape.kind = ShapeKind::Sphere;
    o.name = "walker_" + std::to_string(i);
    o.motion.kind = MotionKind::RandomAcceleration;
    o.motion.initial_velocity = dimension == 2 ? Vec3(1.0, -0.5, 0) : Vec3(1.0, -0.5, 0.5);
    o.motion.max_acceleration = 3.0;
    o.motion.max_speed = 2.0;
    s.obstacles.push_back(o);
  }
  validateScene(s);
  return std::make_shared<const Scene>(s);
}

bool bitEqual(const Vec3& a, const Vec3& b) {
  return std::memcmp(a.data(), b.data(), 24) == 0;
}

TEST(Motion, StaticObstacleStaysAtItsCenter) {
  Scene s = baseScene();
  s.obstacles.push_back(circle(Vec3(2, 1, 0)));
  DynamicScene dyn(std::make_shared<const Scene>(s));
  for (double t : {0.0, 0.3, 7.0, 1e6}) {
    EXPECT_TRUE(bitEqual(dyn.position(0, t), Vec3(2, 1, 0)));
    EXPECT_TRUE(bitEqual(dyn.velocity(0, t), Vec3::Zero()));
  }
}

TEST(Motion, BounceMatchesBruteForceSimulation) {
  Scene s = baseScene();
  Obstacle o = circle(Vec3(2.0, 1.0, 0));
  o.motion.kind = MotionKind::Bounce;
  o.motion.velocity = Vec3(1.7, -0.65, 0);
  o.motion.lower = Vec3(0.5, 0.25, 0);
  o.motion.upper = Vec3(3.25, 2.5, 0);
  s.obstacles.push_back(o);
  validateScene(s);
  DynamicScene dyn(std::make_shared<const Scene>(s));

  // Small-step simulation with exact reflection of the overshoot.
  Vec3 p = o.center;
  Vec3 v = o.motion.velocity;
  const double h = 1e-3;
  int reflections = 0;
  for (int k = 1; k <= 30000; ++k) {
    p += v * h;
    for (int d = 0; d < 2; ++d) {
      if (p[d] > o.motion.upper[d]) {
        p[d] = 2 * o.motion.upper[d] - p[d];
        v[d] = -v[d];
        ++reflections;
      } else if (p[d] < o.motion.lower[d]) {
        p[d] = 2 * o.motion.lower[d] - p[d];
        v[d] = -v[d];
        ++reflections;
      }
    }
    if (k % 250 == 0) {
      const double t = k * h;
      const Vec3 q = dyn.position(0, t);
      ASSERT_NEAR(q.x(), p.x(), 1e-9) << "t = " << t;
      ASSERT_NEAR(q.y(), p.y(), 1e-9) << "t = " << t;
      EXPECT_EQ(q.z(), 0.0);
      const Vec3 w = dyn.velocity(0, t);
      // Away from the walls the velocity signs agree exactly.
      for (int d = 0; d < 2; ++d) {
        if (p[d] - o.motion.lower[d] > 1e-6 && o.motion.upper[d] - p[d] > 1e-6) {
          EXPECT_EQ(w[d], v[d]) << "t = " << t << " d = " << d;
        }
      }
    }
  }
  EXPECT_GT(reflections, 20);
  EXPECT_TRUE(bitEqual(dyn.position(0, 0.0), o.center));
}

TEST(Motion, BounceComponentWithZeroVelocityOrRangeStays) {
  Scene s = baseScene();
  Obstacle o = circle(Vec3(2.0, 1.0, 0));
  o.motion.kind = MotionKind::Bounce;
  o.motion.velocity = Vec3(1.0, 0.0, 0);
  o.motion.lower = Vec3(1.0, 1.0, 0);
  o.motion.upper = Vec3(3.0, 1.0, 0);  // no room in y: allowed since vy = 0
  s.obstacles.push_back(o);
  validateScene(s);
  DynamicScene dyn(std::make_shared<const Scene>(s));
  EXPECT_DOUBLE_EQ(dyn.position(0, 0.5).x(), 2.5);
  EXPECT_DOUBLE_EQ(dyn.position(0, 1.5).x(), 2.5);  // reflected at 3.0 after 1 s
  EXPECT_DOUBLE_EQ(dyn.velocity(0, 1.5).x(), -1.0);
  EXPECT_DOUBLE_EQ(dyn.position(0, 4.0).x(), 2.0);  // one full period of 4 s
  for (double t : {0.0, 1.0, 3.3, 100.0}) EXPECT_EQ(dyn.position(0, t).y(), 1.0);
}

TEST(Motion, WaypointsPassEachPointAtItsArcLengthTime) {
  Scene s = baseScene();
  s.workspace.upper = Vec3(20, 20, 0);
  Obstacle o = circle(Vec3(1, 1, 0));
  o.motion.kind = MotionKind::Waypoints;
  o.motion.points = {Vec3(4, 1, 0), Vec3(4, 5, 0), Vec3(4, 5, 0) /* repeated: zero-length leg */};
  o.motion.speed = 2.0;
  s.obstacles.push_back(o);
  validateScene(s);
  DynamicScene dyn(std::make_shared<const Scene>(s));
  // Legs: 3 m, 4 m, 0 m, back 5 m: perimeter 12 m, period 6 s.
  const double times[] = {0.0, 1.5, 3.5, 6.0, 7.5, 9.5, 12.0};
  const Vec3 points[] = {Vec3(1, 1, 0), Vec3(4, 1, 0), Vec3(4, 5, 0), Vec3(1, 1, 0),
                         Vec3(4, 1, 0), Vec3(4, 5, 0), Vec3(1, 1, 0)};
  for (int k = 0; k < 7; ++k) {
    const Vec3 p = dyn.position(0, times[k]);
    EXPECT_NEAR((p - points[k]).norm(), 0.0, 1e-12) << "t = " << times[k];
  }
  EXPECT_TRUE(bitEqual(dyn.position(0, 0.0), o.center));
  // Mid-legs: constant speed along the leg direction.
  EXPECT_NEAR((dyn.position(0, 0.75) - Vec3(2.5, 1, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((dyn.velocity(0, 0.75) - Vec3(2, 0, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((dyn.velocity(0, 2.5) - Vec3(0, 2, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((dyn.velocity(0, 4.75) - Vec3(-1.2, -1.6, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((dyn.position(0, 4.75) - Vec3(2.5, 3, 0)).norm(), 0.0, 1e-12);
}

TEST(Motion, RandomAccelerationIsDeterministicPerRun) {
  const auto scene = randomScene(2);
  DynamicScene a(scene, 3), b(scene, 3), c(scene, 4);
  const auto other_seed = randomScene(2, 12);
  DynamicScene d(other_seed, 3);
  bool differs_run = false, differs_seed = false;
  // Up to 3x the horizon: beyond the precomputed span, through the lazy extension.
  for (double t = 0.0; t <= 30.0; t += 0.37) {
    for (std::size_t i = 0; i < scene->obstacles.size(); ++i) {
      ASSERT_TRUE(bitEqual(a.position(i, t), b.position(i, t))) << t;
      ASSERT_TRUE(bitEqual(a.velocity(i, t), b.velocity(i, t))) << t;
      differs_run |= !bitEqual(a.position(i, t), c.position(i, t));
      differs_seed |= !bitEqual(a.position(i, t), d.position(i, t));
    }
  }
  EXPECT_TRUE(differs_run);
  EXPECT_TRUE(differs_seed);
  // Querying out of order or late gives the same numbers as querying in order.
  DynamicScene late(scene, 3);
  EXPECT_TRUE(bitEqual(late.position(2, 29.6), a.position(2, 29.6)));
  // Obstacles do not share one stream: identical specs move differently.
  EXPECT_FALSE(
      bitEqual(a.velocity(0, 5.0) - a.velocity(0, 0.0), a.velocity(1, 5.0) - a.velocity(1, 0.0)));
}

TEST(Motion, RandomAccelerationRespectsSpeedAccelerationAndBounds) {
  for (int dim : {2, 3}) {
    const auto scene = randomScene(dim);
    DynamicScene dyn(scene, 1);
    const double dt = scene->horizon.dt;
    for (std::size_t i = 0; i < scene->obstacles.size(); ++i) {
      const MotionSpec& m = scene->obstacles[i].motion;
      EXPECT_TRUE(bitEqual(dyn.position(i, 0.0), scene->obstacles[i].center));
      EXPECT_TRUE(bitEqual(dyn.velocity(i, 0.0), m.initial_velocity));
      bool accelerated = false;
      for (int k = 1; k <= 60; ++k) {
        // Just before and at the step boundary: the jump is the clipped acceleration * dt.
        const Vec3 before = dyn.velocity(i, k * dt - 1e-9);
        const Vec3 after = dyn.velocity(i, k * dt);
        EXPECT_LE((after - before).norm(), m.max_acceleration * dt + 1e-12) << k;
        accelerated |= (after - before).norm() > 1e-3;
      }
      EXPECT_TRUE(accelerated);
      Vec3 prev = dyn.position(i, 0.0);
      const double h = 0.01;
      for (double t = h; t <= 40.0; t += h) {
        const Vec3 p = dyn.position(i, t);
        const Vec3 v = dyn.velocity(i, t);
        EXPECT_LE(v.norm(), m.max_speed * (1 + 1e-12));
        ASSERT_TRUE(scene->workspace.contains(p)) << "t = " << t;
        // Continuous: never moves faster than max_speed, also across steps and reflections.
        ASSERT_LE((p - prev).norm(), m.max_speed * h * (1 + 1e-6) + 1e-12) << "t = " << t;
        if (dim == 2) {
          EXPECT_EQ(p.z(), 0.0);
        }
        prev = p;
      }
    }
  }
}

TEST(Motion, RandomAccelerationIsThreadSafeBeyondThePrecomputedSpan) {
  const auto scene = randomScene(2);
  DynamicScene reference(scene, 9);
  std::vector<Vec3> expected;
  for (int k = 0; k < 400; ++k) expected.push_back(reference.position(k % 4, 20.0 + 0.25 * k));

  DynamicScene shared(scene, 9);
  std::vector<int> mismatches(4, 0);
  std::vector<std::thread> threads;
  for (int w = 0; w < 4; ++w) {
    threads.emplace_back([&, w] {
      for (int k = 399 - w; k >= 0; --k) {
        if (!bitEqual(shared.position(k % 4, 20.0 + 0.25 * k), expected[k])) ++mismatches[w];
      }
    });
  }
  for (auto& t : threads) t.join();
  for (int m : mismatches) EXPECT_EQ(m, 0);
}

TEST(Motion, PredictionExtrapolatesTheCurrentStateLinearly) {
  auto scene = std::make_shared<const Scene>(parseScene(testing::kValidScene2D));
  DynamicScene dyn(scene, 2);
  dyn.advance(1.5);
  dyn.advance(1.75);
  EXPECT_DOUBLE_EQ(dyn.time(), 3.25);
  for (std::size_t i = 0; i < dyn.obstacleCount(); ++i) {
    const Vec3 p = dyn.position(i, 3.25);
    const Vec3 v = dyn.velocity(i, 3.25);
    for (double t : {3.25, 4.0, 10.0, 1.0}) {
      EXPECT_TRUE(bitEqual(dyn.predictedPosition(i, t), p + v * (t - 3.25)));
      const ObstaclePose pose = dyn.predictedPose(i, t);
      EXPECT_TRUE(bitEqual(pose.translation, p + v * (t - 3.25)));
      EXPECT_TRUE(pose.rotation == scene->obstacles[i].rotation);
    }
    const ObstaclePose truth = dyn.pose(i, 7.0);
    EXPECT_TRUE(bitEqual(truth.translation, dyn.position(i, 7.0)));
    EXPECT_TRUE(truth.rotation == scene->obstacles[i].rotation);
  }
  // The guard bounces: far-ahead prediction leaves its range, the truth does not.
  EXPECT_DOUBLE_EQ(dyn.position(3, 3.25).x(), 13.125);  // reflected at 14 after 2.67 s
  EXPECT_LT(dyn.predictedPosition(3, 100.0).x(), 6.0);
  EXPECT_GE(dyn.position(3, 100.0).x(), 6.0);
  dyn.reset();
  EXPECT_EQ(dyn.time(), 0.0);
}

TEST(Motion, InvalidTimesAndIndicesThrow) {
  auto scene = std::make_shared<const Scene>(parseScene(testing::kValidScene2D));
  DynamicScene dyn(scene);
  EXPECT_THROW(dyn.advance(0.0), std::invalid_argument);
  EXPECT_THROW(dyn.advance(-0.5), std::invalid_argument);
  EXPECT_THROW(dyn.advance(std::nan("")), std::invalid_argument);
  EXPECT_THROW(dyn.advance(INFINITY), std::invalid_argument);
  EXPECT_EQ(dyn.time(), 0.0);
  for (std::size_t i = 0; i < dyn.obstacleCount(); ++i) {
    EXPECT_THROW(dyn.position(i, -1e-9), std::invalid_argument);
    EXPECT_THROW(dyn.velocity(i, std::nan("")), std::invalid_argument);
    EXPECT_THROW(dyn.pose(i, -1.0), std::invalid_argument);
  }
  EXPECT_THROW(dyn.position(dyn.obstacleCount(), 0.0), std::out_of_range);
  EXPECT_THROW(dyn.predictedPosition(0, INFINITY), std::invalid_argument);
  EXPECT_THROW(DynamicScene(nullptr), std::invalid_argument);
  EXPECT_THROW(dyn.position(4, 1e12), std::out_of_range);  // random walk beyond its span
}

}  // namespace
}  // namespace posh::scene
