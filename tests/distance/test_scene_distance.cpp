// SceneDistance against independent analytic distances (test_distance_common.h), its gradients
// against central finite differences, broadphase against brute force on moving scenes, and the
// FCL-defect cases of docs/design.md §7 (deep penetration, several penetrating obstacles).

#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <new>

#include "posh/scene/SceneDistance.h"
#include "test_distance_common.h"

// Global allocation counter, defined with the replaced operator new in alloc_counter.cpp.
extern std::atomic<long> g_allocations;

namespace posh::scene {
namespace {

using testing::Reference;
using Options = SceneDistanceOptions;

// [m], the required accuracy: the closed forms are exact up to rounding (the largest error over
// the Accuracy cases is about 1e-14 m, printed per shape), so 1e-12 m leaves a 100x margin.
constexpr double kTolerance = 1e-12;
constexpr double kFdStep = 1e-6;  // [m], central differences
constexpr double kGradTolerance = 1e-5;
constexpr double kNearSurface = 0.1;  // [m]
constexpr double kKinkSkip = 1e-4;    // [m], no gradient check closer than this to a kink

/// Reference distance of p to obstacle o placed at `pose` (world frame, independent code).
Reference referenceAt(const Obstacle& o, const ObstaclePose& pose, const Vec3& p) {
  const Eigen::Vector2d p2 = p.head<2>();
  const Eigen::Vector2d c2 = pose.translation.head<2>();
  switch (o.shape.kind) {
    case ShapeKind::Circle:
      return testing::refBall(Vec3(p.x(), p.y(), 0.0), Vec3(c2.x(), c2.y(), 0.0), o.shape.radius);
    case ShapeKind::Box2D: {
      const double angle = std::atan2(pose.rotation(1, 0), pose.rotation(0, 0));
      return testing::refPolygon(
          p2, testing::boxCorners(c2, o.shape.size.x(), o.shape.size.y(), angle));
    }
    case ShapeKind::Polygon: {
      std::vector<Eigen::Vector2d> world;
      for (const auto& v : o.shape.vertices)
        world.push_back(c2 + pose.rotation.topLeftCorner<2, 2>() * v);
      return testing::refPolygon(p2, world);
    }
    case ShapeKind::Sphere:
      return testing::refBall(p, pose.translation, o.shape.radius);
    case ShapeKind::Box3D:
      return testing::refBox3D(p, pose.translation, pose.rotation, o.shape.size);
    case ShapeKind::Cylinder:
      return testing::refCylinder(p, pose.translation, pose.rotation.col(2), o.shape.radius,
                                  o.shape.length);
    case ShapeKind::Capsule:
      return testing::refCapsule(p, pose.translation, pose.rotation.col(2), o.shape.radius,
                                 o.shape.length);
  }
  return {};
}

/// Bounding radius about the reference point, computed here (not Shape::boundingRadius).
double boundRadius(const Obstacle& o) {
  const Shape& s = o.shape;
  switch (s.kind) {
    case ShapeKind::Circle:
    case ShapeKind::Sphere:
      return s.radius;
    case ShapeKind::Box2D:
    case ShapeKind::Box3D:
      return 0.5 * s.size.norm();
    case ShapeKind::Polygon: {
      double r = 0.0;
      for (const auto& v : s.vertices) r = std::max(r, v.norm());
      return r;
    }
    case ShapeKind::Cylinder:
      return std::hypot(s.radius, 0.5 * s.length);
    case ShapeKind::Capsule:
      return s.radius + 0.5 * s.length;
  }
  return 1.0;
}

/// Half extents of the shape's local bounding box (points drawn in it are mostly inside).
Vec3 localHalfExtents(const Obstacle& o) {
  const Shape& s = o.shape;
  switch (s.kind) {
    case ShapeKind::Box2D:
    case ShapeKind::Box3D:
      return 0.5 * s.size;
    case ShapeKind::Cylinder:
      return Vec3(s.radius, s.radius, 0.5 * s.length);
    case ShapeKind::Capsule:
      return Vec3(s.radius, s.radius, 0.5 * s.length + s.radius);
    default: {
      const double r = boundRadius(o);
      return Vec3(r, r, o.shape.kind == ShapeKind::Sphere ? r : 0.0);
    }
  }
}

ObstaclePose initialPose(const Obstacle& o) {
  ObstaclePose pose;
  pose.translation = o.center;
  pose.rotation = o.rotation;
  return pose;
}

/// A random obstacle of the given kind, reference point within [-20, 20]^d.
Obstacle randomObstacle(ShapeKind kind, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> pos(-20.0, 20.0), ang(-M_PI, M_PI), len(0.2, 6.0),
      rad(0.2, 4.0);
  const Eigen::Vector2d c2(pos(rng), pos(rng));
  const Vec3 c3(pos(rng), pos(rng), pos(rng));
  switch (kind) {
    case ShapeKind::Circle:
      return testing::circleObstacle(c2, rad(rng));
    case ShapeKind::Box2D:
      return testing::box2DObstacle(c2, len(rng), len(rng), ang(rng));
    case ShapeKind::Polygon: {
      auto poly = testing::randomConvexPolygon(rng, rad(rng) + 0.3);
      for (auto& v : poly) v += c2;
      return testing::polygonObstacle(poly);
    }
    case ShapeKind::Sphere:
      return testing::obstacle3D(kind, c3, Eigen::Matrix3d::Identity(), rad(rng), 0.0,
                                 Vec3::Zero());
    case ShapeKind::Box3D:
      return testing::obstacle3D(kind, c3, testing::rpy(ang(rng), ang(rng), ang(rng)), 0.0, 0.0,
                                 Vec3(len(rng), len(rng), len(rng)));
    case ShapeKind::Cylinder:
    case ShapeKind::Capsule:
      return testing::obstacle3D(kind, c3, testing::rpy(ang(rng), ang(rng), ang(rng)), rad(rng),
                                 len(rng) + 0.5, Vec3::Zero());
  }
  return {};
}

/// Unique test-name spelling (toString gives "box" for both box kinds).
std::string kindName(ShapeKind k) {
  switch (k) {
    case ShapeKind::Box2D:
      return "box2d";
    case ShapeKind::Box3D:
      return "box3d";
    default:
      return toString(k);
  }
}

bool is2D(ShapeKind k) {
  return k == ShapeKind::Circle || k == ShapeKind::Box2D || k == ShapeKind::Polygon;
}

struct World {
  std::shared_ptr<const Scene> scene;
  std::unique_ptr<DynamicScene> dynamic;
};

World makeWorld(int dimension, std::vector<Obstacle> obstacles) {
  Scene s = testing::emptyScene(dimension);
  s.obstacles = std::move(obstacles);
  World w;
  w.scene = std::make_shared<const Scene>(std::move(s));
  w.dynamic = std::make_unique<DynamicScene>(w.scene);
  return w;
}

double queryOne(const SceneDistance& sd, const Vec3& p, ObstacleDistance* od = nullptr) {
  return sd.minDistance(p, 0.0, od);
}

// ---- accuracy against the analytic references ------------------------------------------------

class Accuracy : public ::testing::TestWithParam<ShapeKind> {};

TEST_P(Accuracy, MatchesAnalyticDistanceAndFiniteDifferences) {
  const ShapeKind kind = GetParam();
  const int dim = is2D(kind) ? 2 : 3;
  std::mt19937_64 rng(1234 + static_cast<int>(kind));
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  constexpr int kObstacles = 1000, kPointsPerObstacle = 20;
  int separated = 0, penetrating = 0, near_surface = 0, gradient_checks = 0;
  double max_err = 0.0, max_err_fcl = 0.0, max_grad_err = 0.0, max_grad_err_fcl = 0.0;
  std::vector<ObstacleDistance> out;
  for (int k = 0; k < kObstacles; ++k) {
    const Obstacle o = randomObstacle(kind, rng);
    World w = makeWorld(dim, {o});
    Options brute;
    brute.use_broadphase = false;
    brute.use_grid = false;
    Options fcl;
    fcl.narrowphase = Options::Narrowphase::FclClosedForm;
    const SceneDistance exact(*w.dynamic), exact_brute(*w.dynamic, brute), via_fcl(*w.dynamic, fcl);
    const double R = boundRadius(o);
    for (int j = 0; j < kPointsPerObstacle; ++j) {
      // Half the points near the centre (mostly penetrating), half around the shape.
      const Vec3 r3(u(rng), u(rng), dim == 3 ? u(rng) : 0.0);
      const Vec3 p = (j % 2 == 0)
                         ? Vec3(o.center + o.rotation * localHalfExtents(o).cwiseProduct(r3))
                         : Vec3(o.center + (1.6 * R + 0.5) * r3);
      const Reference ref = referenceAt(o, initialPose(o), p);
      (ref.d < 0.0 ? penetrating : separated) += 1;
      if (std::abs(ref.d) < kNearSurface) ++near_surface;

      exact.distances(p, testing::kInf, 0.0, out);
      ASSERT_EQ(out.size(), 1u);
      const ObstacleDistance od = out[0];
      max_err = std::max(max_err, std::abs(od.distance - ref.d));
      ASSERT_NEAR(od.distance, ref.d, kTolerance) << "point " << p.transpose();
      ASSERT_NEAR(od.gradient.norm(), 1.0, 1e-12);
      if (dim == 2) {
        ASSERT_EQ(od.gradient.z(), 0.0);
      }

      ObstacleDistance od_brute;
      EXPECT_EQ(queryOne(exact_brute, p, &od_brute), od.distance);
      EXPECT_EQ(od_brute.gradient, od.gradient);

      ObstacleDistance od_fcl;
      const double d_fcl = queryOne(via_fcl, p, &od_fcl);
      max_err_fcl = std::max(max_err_fcl, std::abs(d_fcl - ref.d));
      ASSERT_NEAR(d_fcl, ref.d, kTolerance) << "FCL narrowphase, point " << p.transpose();
      ASSERT_TRUE(od_fcl.gradient.allFinite());
      if (dim == 2) {
        ASSERT_EQ(od_fcl.gradient.z(), 0.0);
      }

      if (ref.kink_margin < kKinkSkip) continue;
      ++gradient_checks;
      for (int axis = 0; axis < dim; ++axis) {
        const Vec3 h = kFdStep * Vec3::Unit(axis);
        const double fd = (queryOne(exact, p + h) - queryOne(exact, p - h)) / (2.0 * kFdStep);
        max_grad_err = std::max(max_grad_err, std::abs(fd - od.gradient[axis]));
        ASSERT_NEAR(od.gradient[axis], fd, kGradTolerance) << "point " << p.transpose();
        max_grad_err_fcl = std::max(max_grad_err_fcl, std::abs(fd - od_fcl.gradient[axis]));
        ASSERT_NEAR(od_fcl.gradient[axis], fd, kGradTolerance)
            << "FCL narrowphase, point " << p.transpose();
      }
    }
  }
  std::printf(
      "[ %-8s ] %d separated, %d penetrating, %d within %.2g m of the surface, %d gradient "
      "checks; max |d err| exact %.2e, fcl %.2e; max |grad err| exact %.2e, fcl %.2e\n",
      kindName(kind).c_str(), separated, penetrating, near_surface, kNearSurface, gradient_checks,
      max_err, max_err_fcl, max_grad_err, max_grad_err_fcl);
  // Both sides of the surface, and the surface itself (where a closed form changes branch and
  // a sign error shows first), are sampled: a point generator that drifted away from the shape
  // would leave the tolerance above untested where it matters.
  EXPECT_GE(near_surface, 1000);  // 1754 to 3211 per shape
  EXPECT_GE(separated, 3000);
  EXPECT_GE(penetrating, 3000);
  EXPECT_GE(gradient_checks, 5000);
}

INSTANTIATE_TEST_SUITE_P(AllShapes, Accuracy,
                         ::testing::Values(ShapeKind::Circle, ShapeKind::Box2D, ShapeKind::Polygon,
                                           ShapeKind::Sphere, ShapeKind::Box3D, ShapeKind::Cylinder,
                                           ShapeKind::Capsule),
                         [](const auto& info) { return kindName(info.param); });

// ---- broadphase == brute force, moving obstacles --------------------------------------------

std::vector<Obstacle> randomScene(int dim, int count, double moving_fraction,
                                  std::mt19937_64& rng) {
  const std::vector<ShapeKind> kinds =
      dim == 2 ? std::vector<ShapeKind>{ShapeKind::Circle, ShapeKind::Box2D, ShapeKind::Polygon}
               : std::vector<ShapeKind>{ShapeKind::Sphere, ShapeKind::Box3D, ShapeKind::Cylinder,
                                        ShapeKind::Capsule};
  std::uniform_real_distribution<double> u01(0.0, 1.0), vel(-2.5, 2.5), spread(-40.0, 40.0);
  std::vector<Obstacle> obstacles;
  for (int i = 0; i < count; ++i) {
    Obstacle o = randomObstacle(kinds[i % kinds.size()], rng);
    // Spread over a larger area than randomObstacle's [-20, 20] so the broadphase has work.
    const Vec3 shift(spread(rng), spread(rng), dim == 3 ? spread(rng) : 0.0);
    o.center += 0.5 * shift;
    if (u01(rng) < moving_fraction) {
      o.motion.kind = MotionKind::Bounce;
      o.motion.velocity = Vec3(vel(rng), vel(rng), dim == 3 ? vel(rng) : 0.0);
      o.motion.lower = o.center - Vec3(8.0, 8.0, dim == 3 ? 8.0 : 0.0);
      o.motion.upper = o.center + Vec3(8.0, 8.0, dim == 3 ? 8.0 : 0.0);
    }
    obstacles.push_back(std::move(o));
  }
  return obstacles;
}

void checkBroadphaseAgainstBruteForce(int dim, int count, std::uint64_t seed, int refresh_after,
                                      bool grid);

void checkBroadphaseAgainstBruteForce(int dim, int count, std::uint64_t seed) {
  // refresh_after = 0: the tree is refitted (the grid rebuilt) at once after every move; the
  // default (64) mixes brute-force queries before the lazy refresh with broadphase queries after.
  for (const bool grid : {false, true})
    for (const int refresh_after : {0, Options().broadphase_refresh_after}) {
      SCOPED_TRACE(std::string(grid ? "grid" : "AABB tree") + ", broadphase_refresh_after " +
                   std::to_string(refresh_after));
      checkBroadphaseAgainstBruteForce(dim, count, seed, refresh_after, grid);
    }
}

void checkBroadphaseAgainstBruteForce(int dim, int count, std::uint64_t seed, int refresh_after,
                                      bool grid) {
  std::mt19937_64 rng(seed);
  World w = makeWorld(dim, randomScene(dim, count, 0.5, rng));
  Options brute_options;
  brute_options.use_broadphase = false;
  brute_options.use_grid = false;
  Options broad_options;
  broad_options.broadphase_refresh_after = refresh_after;
  broad_options.use_grid = grid;
  broad_options.grid_min_obstacles = 0;
  broad_options.broadphase_min_obstacles = 0;
  const SceneDistance broad(*w.dynamic, broad_options), brute(*w.dynamic, brute_options);
  std::uniform_real_distribution<double> pos(-45.0, 45.0), cut(0.0, 8.0);
  std::vector<ObstacleDistance> a, b;
  // Times out of order and repeated, so the cache and the AABB refresh are both exercised.
  const double times[] = {0.0, 0.25, 3.0, 7.5, 3.0, 19.9, 0.0, 41.3};
  int reported = 0;
  for (const double t : times) {
    for (int j = 0; j < 150; ++j) {
      const Vec3 p(pos(rng), pos(rng), dim == 3 ? pos(rng) : 0.0);
      const double cutoff = j == 0 ? testing::kInf : (j == 1 ? -0.5 : cut(rng));
      broad.distances(p, cutoff, t, a);
      brute.distances(p, cutoff, t, b);
      ASSERT_EQ(a.size(), b.size()) << "t " << t << " p " << p.transpose();
      for (std::size_t k = 0; k < a.size(); ++k) {
        ASSERT_EQ(a[k].obstacle, b[k].obstacle);
        ASSERT_EQ(a[k].distance, b[k].distance);
        ASSERT_EQ(a[k].gradient, b[k].gradient);
        if (k > 0) {
          ASSERT_LT(a[k - 1].obstacle, a[k].obstacle);  // ordered by index
        }
      }
      reported += static_cast<int>(a.size());
      // Completeness and exactness against the reference at the scene's own poses.
      std::size_t next = 0;
      for (std::size_t i = 0; i < w.scene->obstacles.size(); ++i) {
        const Reference ref = referenceAt(w.scene->obstacles[i], w.dynamic->pose(i, t), p);
        const bool listed = next < a.size() && a[next].obstacle == i;
        if (listed) {
          ASSERT_NEAR(a[next].distance, ref.d, kTolerance);
          ++next;
        } else {
          ASSERT_GE(ref.d, cutoff - 1e-9) << "missed obstacle " << i << " at t " << t;
        }
      }
      ObstacleDistance na, nb;
      ASSERT_EQ(broad.minDistance(p, t, &na), brute.minDistance(p, t, &nb));
      ASSERT_EQ(na.obstacle, nb.obstacle);
    }
  }
  EXPECT_GT(reported, 150);  // the comparison was not vacuous
}

TEST(Broadphase, EqualsBruteForce2DWithMovingObstacles) {
  checkBroadphaseAgainstBruteForce(2, 30, 1);
  checkBroadphaseAgainstBruteForce(2, 90, 2);
  checkBroadphaseAgainstBruteForce(2, 200, 3);
  checkBroadphaseAgainstBruteForce(2, 320, 6);  // minDistance uses the tree above 200
}

TEST(Broadphase, GridWithHugeObstaclesEqualsBruteForce) {
  // 300 discs of radius 100-300 m over a 40 m square: at the finest cells every disc would span
  // every cell (20 M entries), so the grid coarsens until it fits its entry budget.
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> pos(-20.0, 20.0), radius(100.0, 300.0);
  std::vector<Obstacle> obstacles;
  for (int i = 0; i < 300; ++i)
    obstacles.push_back(testing::circleObstacle({pos(rng), pos(rng)}, radius(rng)));
  World w = makeWorld(2, obstacles);
  Options grid_options, brute_options;
  grid_options.broadphase_refresh_after = 0;
  brute_options.use_grid = false;
  brute_options.use_broadphase = false;
  const SceneDistance grid(*w.dynamic, grid_options), brute(*w.dynamic, brute_options);
  std::uniform_real_distribution<double> probe(-350.0, 350.0);
  std::vector<ObstacleDistance> a, b;
  std::size_t reported = 0;
  for (int j = 0; j < 400; ++j) {
    const Vec3 p(probe(rng), probe(rng), 0.0);
    grid.distances(p, 1.5, 0.0, a);
    brute.distances(p, 1.5, 0.0, b);
    ASSERT_EQ(a.size(), b.size()) << p.transpose();
    for (std::size_t k = 0; k < a.size(); ++k) {
      ASSERT_EQ(a[k].obstacle, b[k].obstacle);
      ASSERT_EQ(a[k].distance, b[k].distance);
    }
    reported += a.size();
  }
  EXPECT_GT(reported, 100u);
  // Far, infinite and NaN points: outside the grid, and as the scan says, nothing near.
  for (const double x : {1e300, -1e300, testing::kInf, std::nan("")}) {
    grid.distances(Vec3(x, 0.0, 0.0), 1.5, 0.0, a);
    brute.distances(Vec3(x, 0.0, 0.0), 1.5, 0.0, b);
    EXPECT_EQ(a.size(), b.size()) << x;
    EXPECT_TRUE(a.empty()) << x;
  }
}

// Obstacles near +-1.6e308 (a scene built in code; the loader's range keeps loaded scenes far
// from that): the grid's extent overflows, so neither the single-time grid nor the prepared
// times' grids can be built; both fall back to the scan, and answer as it does.
TEST(Broadphase, GridOverAnInfiniteExtentFallsBackToTheScan) {
  std::mt19937_64 rng(23);
  std::vector<Obstacle> obstacles = randomScene(2, 12, 1.0, rng);
  obstacles.push_back(testing::circleObstacle({1.6e308, 0.0}, 1.0));
  obstacles.push_back(testing::circleObstacle({-1.6e308, 0.0}, 1.0));
  World w = makeWorld(2, obstacles);
  Options grid_options, brute_options;
  grid_options.grid_min_obstacles = 0;
  grid_options.broadphase_refresh_after = 0;
  brute_options.use_grid = false;
  brute_options.use_broadphase = false;
  const SceneDistance grid(*w.dynamic, grid_options), prepared(*w.dynamic, grid_options),
      brute(*w.dynamic, brute_options);
  const std::vector<double> times = {0.0, 0.5, 1.0};
  prepared.prepareTimes(times, 3.0);
  std::uniform_real_distribution<double> pos(-45.0, 45.0);
  std::vector<ObstacleDistance> a, b, c;
  std::size_t reported = 0;
  for (int j = 0; j < 300; ++j) {
    const double t = times[static_cast<std::size_t>(j) % times.size()];
    const Vec3 p(pos(rng), pos(rng), 0.0);
    grid.distances(p, 3.0, t, a);
    prepared.distances(p, 3.0, t, b);
    brute.distances(p, 3.0, t, c);
    ASSERT_EQ(a.size(), c.size());
    ASSERT_EQ(b.size(), c.size());
    for (std::size_t k = 0; k < c.size(); ++k) {
      ASSERT_EQ(a[k].obstacle, c[k].obstacle);
      ASSERT_EQ(b[k].obstacle, c[k].obstacle);
      ASSERT_EQ(a[k].distance, c[k].distance);
      ASSERT_EQ(b[k].distance, c[k].distance);
    }
    reported += c.size();
  }
  EXPECT_GT(reported, 20u);
}

TEST(Broadphase, EqualsBruteForce3DWithMovingObstacles) {
  checkBroadphaseAgainstBruteForce(3, 30, 4);
  checkBroadphaseAgainstBruteForce(3, 200, 5);
}

TEST(Poses, PredictedPosesFollowTheSceneTime) {
  std::mt19937_64 rng(9);
  World w = makeWorld(2, randomScene(2, 40, 1.0, rng));
  Options options;
  options.poses = Options::Poses::Predicted;
  const SceneDistance sd(*w.dynamic, options);
  std::uniform_real_distribution<double> pos(-45.0, 45.0);
  std::vector<ObstacleDistance> out;
  for (int step = 0; step < 4; ++step) {
    for (const double t : {w.dynamic->time(), w.dynamic->time() + 2.0, 6.0}) {
      for (int j = 0; j < 50; ++j) {
        const Vec3 p(pos(rng), pos(rng), 0.0);
        sd.distances(p, testing::kInf, t, out);
        ASSERT_EQ(out.size(), w.scene->obstacles.size());
        for (const ObstacleDistance& od : out) {
          const Reference ref = referenceAt(w.scene->obstacles[od.obstacle],
                                            w.dynamic->predictedPose(od.obstacle, t), p);
          ASSERT_NEAR(od.distance, ref.d, kTolerance) << "step " << step << " t " << t;
        }
      }
    }
    w.dynamic->advance(1.5);  // same query times, new prediction origin: the cache must notice
  }
}

// prepareTimes() must not change any result: prepared times (per-time poses and swept grids),
// unprepared times and minDistance all equal an unprepared source's answers to the bit, for true
// and predicted poses, in 2D and 3D, also after the scene time moves (stale predicted frames).
// With `region`, prepareTimesNear() promises a box smaller than the scene: queries inside it and
// outside it (which the promise does not cover) must be exact as well.
void checkPreparedTimes(int dim, int count, Options::Poses poses, std::uint64_t seed,
                        bool region = false) {
  std::mt19937_64 rng(seed);
  World w = makeWorld(dim, randomScene(dim, count, 0.7, rng));
  Options options;
  options.poses = poses;
  options.grid_min_obstacles = 0;
  const SceneDistance prepared(*w.dynamic, options), plain(*w.dynamic, options);
  std::uniform_real_distribution<double> pos(-45.0, 45.0), cut(0.0, 8.0);
  std::vector<ObstacleDistance> a, b;
  int reported = 0;
  for (int step = 0; step < 3; ++step) {
    std::vector<double> times;
    for (int layer = 0; layer < 8; ++layer)
      for (int k = 0; k < 4; ++k) times.push_back(w.dynamic->time() + 0.5 * layer + 0.125 * k);
    if (region) {
      prepared.prepareTimesNear(times, 8.0, Vec3::Constant(-15.0), Vec3::Constant(15.0));
    } else {
      prepared.prepareTimes(times, 8.0);
    }
    times.push_back(w.dynamic->time() + 0.3);  // not prepared
    for (int j = 0; j < 400; ++j) {
      const double t = times[static_cast<std::size_t>(j) % times.size()];
      // Near an obstacle (true pose), so that most queries have hits.
      const std::size_t near = static_cast<std::size_t>(j) % w.scene->obstacles.size();
      const Vec3 p = w.dynamic->position(near, t) +
                     Vec3(0.2 * pos(rng), 0.2 * pos(rng), dim == 3 ? 0.2 * pos(rng) : 0.0);
      const double cutoff = j % 7 == 0 ? 12.0 : cut(rng);  // 12 m: above the prepared 8 m
      prepared.distances(p, cutoff, t, a);
      plain.distances(p, cutoff, t, b);
      ASSERT_EQ(a.size(), b.size()) << "t " << t;
      for (std::size_t k = 0; k < a.size(); ++k) {
        ASSERT_EQ(a[k].obstacle, b[k].obstacle);
        ASSERT_EQ(a[k].distance, b[k].distance);
        ASSERT_EQ(a[k].gradient, b[k].gradient);
      }
      reported += static_cast<int>(a.size());
      ObstacleDistance na, nb;
      ASSERT_EQ(prepared.minDistance(p, t, &na), plain.minDistance(p, t, &nb));
      ASSERT_EQ(na.obstacle, nb.obstacle);
    }
    // Predicted frames belong to the scene time they were made at: after this, the same times
    // must be answered from the new prediction origin (checked in the next round before the
    // next prepareTimes, then again after it).
    w.dynamic->advance(1.0);
    for (int j = 0; j < 50; ++j) {
      const Vec3 p(pos(rng), pos(rng), dim == 3 ? pos(rng) : 0.0);
      const double t = times[static_cast<std::size_t>(j) % times.size()];
      prepared.distances(p, 3.0, t, a);
      plain.distances(p, 3.0, t, b);
      ASSERT_EQ(a.size(), b.size());
      for (std::size_t k = 0; k < a.size(); ++k) ASSERT_EQ(a[k].distance, b[k].distance);
    }
  }
  EXPECT_GT(reported, 400);  // not vacuous
}

TEST(PreparedTimes, EqualUnpreparedQueries2D) {
  checkPreparedTimes(2, 40, Options::Poses::Predicted, 21);
  checkPreparedTimes(2, 40, Options::Poses::True, 22);
  checkPreparedTimes(2, 5, Options::Poses::Predicted, 23);  // few obstacles: no grid
}

TEST(PreparedTimes, EqualUnpreparedQueries3D) {
  checkPreparedTimes(3, 40, Options::Poses::Predicted, 24);
  checkPreparedTimes(3, 40, Options::Poses::True, 25);
}

TEST(PreparedTimes, NearABoxEqualUnpreparedQueriesInsideAndOutsideIt) {
  checkPreparedTimes(2, 40, Options::Poses::Predicted, 26, true);
  checkPreparedTimes(2, 40, Options::Poses::True, 27, true);
  checkPreparedTimes(3, 40, Options::Poses::Predicted, 28, true);
}

// ---- a long route: the reach index behind prepareTimesNear, minDistance, obstacleDiscsNear ----

// A strip `length` m long with static obstacles all along it and moving ones of every motion
// kind (bounce, some starting outside their range; waypoint loops; random acceleration; recorded
// tracks that appear late), so that a receding horizon's box sees only a few of them and the
// others must be left out without changing any answer.
World routeWorld(int dim, double length, std::mt19937_64& rng) {
  Scene s = testing::emptyScene(dim);
  s.workspace.lower = Vec3(0.0, 0.0, 0.0);
  s.workspace.upper = Vec3(length, 30.0, dim == 3 ? 10.0 : 0.0);
  s.horizon.duration = 200.0;
  s.horizon.dt = 0.5;
  const std::vector<ShapeKind> kinds =
      dim == 2 ? std::vector<ShapeKind>{ShapeKind::Circle, ShapeKind::Box2D, ShapeKind::Polygon}
               : std::vector<ShapeKind>{ShapeKind::Sphere, ShapeKind::Box3D, ShapeKind::Cylinder,
                                        ShapeKind::Capsule};
  std::uniform_real_distribution<double> along(0.0, length), across(0.0, 30.0), up(0.0, 10.0),
      u01(0.0, 1.0), vel(-1.5, 1.5), leg(-20.0, 20.0);
  const auto place = [&]() { return Vec3(along(rng), across(rng), dim == 3 ? up(rng) : 0.0); };
  const int count = static_cast<int>(length / 2.0);
  for (int i = 0; i < count; ++i) {
    Obstacle o = randomObstacle(kinds[static_cast<std::size_t>(i) % kinds.size()], rng);
    o.center = place();  // shapes (polygon vertices too) are relative to the centre
    o.name = "o" + std::to_string(i);
    const int kind = i % 10;  // 0-4 static, then the moving kinds
    const Vec3 axes(1.0, 1.0, dim == 3 ? 1.0 : 0.0);
    if (kind == 5) {
      o.motion.kind = MotionKind::Bounce;
      o.motion.velocity = Vec3(vel(rng), vel(rng), dim == 3 ? vel(rng) : 0.0);
      // Every third range lies beside the start: the body travels into it first.
      const Vec3 shift = i % 3 == 0 ? Vec3(12.0 * axes) : Vec3::Zero();
      o.motion.lower = o.center + shift - 8.0 * axes;
      o.motion.upper = o.center + shift + 8.0 * axes;
    } else if (kind == 6 || kind == 7) {
      o.motion.kind = MotionKind::Waypoints;
      for (int k = 0; k < 2 + i % 2; ++k) {
        o.motion.points.push_back(o.center +
                                  Vec3(leg(rng), 0.5 * leg(rng), dim == 3 ? 0.2 * leg(rng) : 0.0));
      }
      o.motion.speed = 0.5 + 1.5 * u01(rng);
    } else if (kind == 8) {
      o.motion.kind = MotionKind::RandomAcceleration;
      o.motion.initial_velocity = Vec3(vel(rng), vel(rng), dim == 3 ? vel(rng) : 0.0);
      o.motion.max_acceleration = 1.0;
      o.motion.max_speed = 1.5;
    } else if (kind == 9) {
      o.motion.kind = MotionKind::Track;
      Vec3 p = o.center;
      const double first = 10.0 * u01(rng);  // absent before its first sample
      for (int k = 0; k <= 100; ++k) {
        o.motion.times.push_back(first + 2.0 * k);
        o.motion.points.push_back(p);
        p += 2.0 * Vec3(vel(rng), vel(rng), dim == 3 ? vel(rng) : 0.0);
      }
      o.motion.present_from = o.motion.times.front();
      o.motion.present_until = o.motion.times.back();
    }
    s.obstacles.push_back(std::move(o));
  }
  World w;
  w.scene = std::make_shared<const Scene>(std::move(s));
  w.dynamic = std::make_unique<DynamicScene>(w.scene);
  return w;
}

// A robot's box sliding along the route with the scene time, its window's times prepared near
// it: every distances() query (inside the box, outside it, above the prepared cut-off, at an
// unprepared time), every minDistance() and every obstacleDiscsNear() must equal an unprepared
// source's answer to the bit. The queries are drawn near the moving obstacles that are in the
// box at the query time, and the test insists that some of those were far from the box at the
// window's first time: a filter that looked at the first time only, or a reachable region that
// missed part of a motion, drops them and fails here.
void checkRoute(int dim, Options::Poses poses, double history_window, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  World w = routeWorld(dim, 240.0, rng);
  Options options;
  options.poses = poses;
  options.history_window = history_window;
  const SceneDistance prepared(*w.dynamic, options), plain(*w.dynamic, options);
  const bool predicted = poses == Options::Poses::Predicted;
  const auto centre = [&](std::size_t i, double t) {
    Vec3 c = predicted ? w.dynamic->predictedPosition(i, t) : w.dynamic->position(i, t);
    if (dim == 2) c.z() = 0.0;
    return c;
  };
  const double prepared_cutoff = 3.0;
  std::uniform_real_distribution<double> u01(0.0, 1.0), jitter(-1.5, 1.5);
  std::vector<ObstacleDistance> a, b;
  std::vector<distance::ObstacleDisc> near_discs, all_discs;
  int entered = 0, reported = 0, moving_discs = 0;
  for (int step = 0; step < 40; ++step) {
    const double now = w.dynamic->time();
    const double x = 5.0 + 1.2 * now;  // the robot's progress
    const Vec3 lo(x - 3.0, 0.0, 0.0), hi(x + 15.0, 30.0, dim == 3 ? 10.0 : 0.0);
    std::vector<double> times;
    for (int k = 0; k <= 80; ++k) times.push_back(now + 0.125 * k);
    prepared.prepareTimesNear(times, prepared_cutoff, lo, hi);
    // Moving obstacles inside the box at each time, to draw queries near.
    for (int j = 0; j < 200; ++j) {
      const bool unprepared = j % 11 == 0;
      const double t =
          unprepared ? now + 0.3 + 1e-3 * j : times[static_cast<std::size_t>(j * 7) % times.size()];
      std::vector<std::size_t> inside;
      for (std::size_t i = 0; i < w.scene->obstacles.size(); ++i) {
        if (!w.scene->obstacles[i].isMoving()) continue;
        const Vec3 c = centre(i, t);
        if ((c.head(dim).array() >= lo.head(dim).array()).all() &&
            (c.head(dim).array() <= hi.head(dim).array()).all()) {
          inside.push_back(i);
        }
      }
      Vec3 p;
      if (j % 8 == 7) {  // outside the promised box: the exact slow path
        p = Vec3(x + 40.0 + 100.0 * u01(rng), 30.0 * u01(rng), dim == 3 ? 10.0 * u01(rng) : 0.0);
      } else if (!inside.empty() && j % 2 == 0) {
        p = centre(inside[static_cast<std::size_t>(j) % inside.size()], t) +
            Vec3(jitter(rng), jitter(rng), dim == 3 ? jitter(rng) : 0.0);
        p = p.cwiseMax(lo).cwiseMin(hi);
      } else {
        p = lo + (hi - lo).cwiseProduct(Vec3(u01(rng), u01(rng), u01(rng)));
      }
      if (dim == 2) p.z() = 0.0;
      const double cutoff = j % 9 == 0 ? 5.0 : prepared_cutoff * u01(rng);
      prepared.distances(p, cutoff, t, a);
      plain.distances(p, cutoff, t, b);
      ASSERT_EQ(a.size(), b.size()) << "step " << step << " t " << t << " p " << p.transpose();
      for (std::size_t k = 0; k < a.size(); ++k) {
        ASSERT_EQ(a[k].obstacle, b[k].obstacle);
        ASSERT_EQ(a[k].distance, b[k].distance);
        ASSERT_EQ(a[k].gradient, b[k].gradient);
        // Far from the box when the window starts, in it by now.
        const std::size_t i = b[k].obstacle;
        const Vec3 c0 = centre(i, times.front());
        const double room = prepared_cutoff + w.scene->obstacles[i].shape.boundingRadius();
        if (w.scene->obstacles[i].isMoving() &&
            ((c0.head(dim).array() < lo.head(dim).array() - room).any() ||
             (c0.head(dim).array() > hi.head(dim).array() + room).any())) {
          ++entered;
        }
      }
      reported += static_cast<int>(b.size());
      ObstacleDistance na, nb;
      ASSERT_EQ(prepared.minDistance(p, t, &na), plain.minDistance(p, t, &nb)) << "t " << t;
      ASSERT_EQ(na.obstacle, nb.obstacle);
      ASSERT_EQ(na.gradient, nb.gradient);
    }
    // The class bookkeeping's discs near a box, against all of them filtered by hand.
    const Vec3 dlo = lo - Vec3(10.0, 10.0, 0.0), dhi = hi + Vec3(10.0, 10.0, 0.0);
    ASSERT_TRUE(prepared.obstacleDiscsNear(now, dlo, dhi, near_discs));
    ASSERT_TRUE(plain.obstacleDiscs(now, all_discs));
    std::size_t k = 0;
    for (const distance::ObstacleDisc& d : all_discs) {
      if ((d.centre.head(dim).array() < dlo.head(dim).array()).any() ||
          (d.centre.head(dim).array() > dhi.head(dim).array()).any()) {
        continue;
      }
      ASSERT_LT(k, near_discs.size());
      ASSERT_EQ(near_discs[k].centre, d.centre);
      ASSERT_EQ(near_discs[k].radius, d.radius);
      ++k;
    }
    ASSERT_EQ(k, near_discs.size());
    for (std::size_t i = 0; i < w.scene->obstacles.size(); ++i) {
      const Vec3 c = w.dynamic->position(i, now);
      if (w.scene->obstacles[i].isMoving() && w.dynamic->present(i, now) &&
          (c.head(dim).array() >= dlo.head(dim).array()).all() &&
          (c.head(dim).array() <= dhi.head(dim).array()).all()) {
        ++moving_discs;
      }
    }
    w.dynamic->advance(3.0);
  }
  EXPECT_GT(reported, 1000);    // not vacuous
  EXPECT_GT(entered, 10);       // obstacles that came into the box during a window
  EXPECT_GT(moving_discs, 40);  // moving obstacles among the discs near the box
}

TEST(ReachIndex, PreparedNearASlidingBoxOnALongRouteEqualsUnprepared2D) {
  checkRoute(2, Options::Poses::True, 0.0, 41);
  checkRoute(2, Options::Poses::Predicted, 0.0, 42);
  checkRoute(2, Options::Poses::Predicted, 1.0, 43);  // fitted velocities
}

TEST(ReachIndex, PreparedNearASlidingBoxOnALongRouteEqualsUnprepared3D) {
  checkRoute(3, Options::Poses::True, 0.0, 44);
  checkRoute(3, Options::Poses::Predicted, 0.0, 45);
}

TEST(PreparedTimes, QueriesDoNotAllocate) {
  std::mt19937_64 rng(12);
  World w = makeWorld(2, randomScene(2, 60, 0.7, rng));
  Options options;
  options.poses = Options::Poses::Predicted;
  const SceneDistance sd(*w.dynamic, options);
  std::vector<double> times;
  for (int k = 0; k < 120; ++k) times.push_back(0.125 * k);
  std::vector<ObstacleDistance> out;
  out.reserve(w.scene->obstacles.size());
  sd.prepareTimes(times, 3.0);  // poses and grids are made here, outside the query loop
  const long before = g_allocations.load();
  std::uniform_real_distribution<double> pos(-45.0, 45.0);
  double sink = 0.0;
  for (int j = 0; j < 2000; ++j) {
    const Vec3 p(pos(rng), pos(rng), 0.0);
    sd.distances(p, 3.0, times[static_cast<std::size_t>(j) % times.size()], out);
    sink += sd.minDistance(p, times[static_cast<std::size_t>(j) % times.size()]);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

// ---- the FCL-defect cases -----------------------------------------------------------------------

TEST(Penetration, ReportsEveryOverlappingObstacleWithItsOwnDepth) {
  // Robot centre at (0.5, 0): inside circle A (depth 1.5), circle B (depth 0.5), box C (depth
  // 0.25 through its top face at y = 0.25), not in the far circle D.
  World w = makeWorld(
      2, {testing::circleObstacle({0.0, 0.0}, 2.0), testing::circleObstacle({2.0, 0.0}, 2.0),
          testing::box2DObstacle({0.5, -0.75}, 6.0, 2.0, 0.0),
          testing::circleObstacle({30.0, 0.0}, 2.0)});
  for (const int mode : {0, 1, 2}) {  // scan, AABB tree, grid
    Options options;
    options.use_broadphase = mode == 1;
    options.broadphase_min_obstacles = 0;
    options.use_grid = mode == 2;
    options.grid_min_obstacles = 0;
    options.broadphase_refresh_after = 0;
    const SceneDistance sd(*w.dynamic, options);
    std::vector<ObstacleDistance> out;
    sd.distances(Vec3(0.5, 0.0, 0.0), 1.0, 0.0, out);
    ASSERT_EQ(out.size(), 3u);
    EXPECT_NEAR(out[0].distance, -1.5, 1e-12);
    EXPECT_NEAR(out[1].distance, -0.5, 1e-12);
    EXPECT_NEAR(out[2].distance, -0.25, 1e-12);
    EXPECT_NEAR((out[0].gradient - Vec3(1, 0, 0)).norm(), 0.0, 1e-12);
    EXPECT_NEAR((out[1].gradient - Vec3(-1, 0, 0)).norm(), 0.0, 1e-12);
    EXPECT_NEAR((out[2].gradient - Vec3(0, 1, 0)).norm(), 0.0, 1e-12);
    ObstacleDistance nearest;
    EXPECT_NEAR(sd.minDistance(Vec3(0.5, 0.0, 0.0), 0.0, &nearest), -1.5, 1e-12);
    EXPECT_EQ(nearest.obstacle, 0u);  // the deepest, not the first penetrating pair found
  }
}

TEST(Penetration, RobotAtEveryShapeCentreNeverAborts) {
  std::mt19937_64 rng(5);
  const auto poly = testing::randomConvexPolygon(rng, 2.0);
  const Obstacle polygon = testing::polygonObstacle(poly);
  // Depth at the centroid = its distance to the nearest edge.
  const double polygon_depth = -testing::refPolygon(polygon.center.head<2>(), poly).d;
  struct Case {
    int dim;
    Obstacle o;
    double depth;
  };
  const std::vector<Case> cases = {
      {2, testing::circleObstacle({1.0, 2.0}, 1.5), 1.5},
      {2, testing::box2DObstacle({1.0, 2.0}, 3.0, 1.0, 0.3), 0.5},
      {2, polygon, polygon_depth},
      {3,
       testing::obstacle3D(ShapeKind::Sphere, Vec3(1, 2, 3), Eigen::Matrix3d::Identity(), 1.5, 0,
                           Vec3::Zero()),
       1.5},
      {3,
       testing::obstacle3D(ShapeKind::Box3D, Vec3(1, 2, 3), testing::rpy(0.1, 0.2, 0.3), 0, 0,
                           Vec3(3, 2, 4)),
       1.0},
      {3,
       testing::obstacle3D(ShapeKind::Cylinder, Vec3(1, 2, 3), testing::rpy(0.4, 0.2, 0.3), 1.5,
                           1.0, Vec3::Zero()),
       0.5},
      {3,
       testing::obstacle3D(ShapeKind::Capsule, Vec3(1, 2, 3), testing::rpy(0.4, 0.2, 0.3), 0.7, 3.0,
                           Vec3::Zero()),
       0.7},
  };
  for (const Case& c : cases) {
    World w = makeWorld(c.dim, {c.o});
    for (const auto narrowphase :
         {Options::Narrowphase::Exact, Options::Narrowphase::FclClosedForm}) {
      Options options;
      options.narrowphase = narrowphase;
      const SceneDistance sd(*w.dynamic, options);
      std::vector<ObstacleDistance> out;
      sd.distances(c.o.center, 0.0, 0.0, out);
      ASSERT_EQ(out.size(), 1u) << kindName(c.o.shape.kind);
      EXPECT_NEAR(out[0].distance, -c.depth, 1e-12) << kindName(c.o.shape.kind);
      EXPECT_TRUE(out[0].gradient.allFinite());
      EXPECT_NEAR(out[0].gradient.norm(), 1.0, 1e-12);
    }
  }
}

TEST(Degenerate, OnTheSurfaceTheDistanceIsZeroAndTheNormalValid) {
  World w = makeWorld(2, {testing::box2DObstacle({0.0, 0.0}, 2.0, 4.0, 0.0),
                          testing::circleObstacle({10.0, 0.0}, 1.0)});
  const SceneDistance sd(*w.dynamic);
  ObstacleDistance od;
  // Face, corner (from the outside the corner is part of the face), disc surface.
  EXPECT_EQ(sd.minDistance(Vec3(1.0, 0.5, 0.0), 0.0, &od), 0.0);
  EXPECT_EQ(od.gradient, Vec3(1, 0, 0));
  EXPECT_EQ(sd.minDistance(Vec3(1.0, 2.0, 0.0), 0.0, &od), 0.0);
  EXPECT_NEAR(od.gradient.norm(), 1.0, 1e-12);
  EXPECT_EQ(sd.minDistance(Vec3(9.0, 0.0, 0.0), 0.0, &od), 0.0);
  EXPECT_EQ(od.obstacle, 1u);
  EXPECT_NEAR((od.gradient - Vec3(-1, 0, 0)).norm(), 0.0, 1e-15);
  // Medial axis of the box (centre): depth 1 through +x (first axis of the tie-break).
  EXPECT_EQ(sd.minDistance(Vec3(0.0, 0.0, 0.0), 0.0, &od), -1.0);
  EXPECT_EQ(od.gradient, Vec3(1, 0, 0));
  // In 2D the z component of the query point is ignored.
  EXPECT_EQ(sd.minDistance(Vec3(3.0, 0.0, 7.0), 0.0), 2.0);
}

TEST(Degenerate, EmptySceneHasNoObstacles) {
  World w = makeWorld(2, {});
  const SceneDistance sd(*w.dynamic);
  std::vector<ObstacleDistance> out(3);
  sd.distances(Vec3::Zero(), 10.0, 0.0, out);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(sd.minDistance(Vec3::Zero(), 0.0), testing::kInf);
  EXPECT_EQ(sd.dimension(), 2);
}

TEST(HotPath, QueriesDoNotAllocate) {
  std::mt19937_64 rng(11);
  World w = makeWorld(2, randomScene(2, 120, 0.5, rng));
  // Brute force, AABB tree with the lazy refit, tree refitted at every move, lazy grid (the
  // grid's arrays are sized once per build, so a build after every move may grow them).
  for (const int mode : {0, 1, 2, 3}) {
    Options options;
    options.use_broadphase = mode == 1 || mode == 2;
    options.use_grid = mode == 3;
    options.broadphase_refresh_after = mode == 2 ? 0 : options.broadphase_refresh_after;
    const SceneDistance sd(*w.dynamic, options);
    std::vector<ObstacleDistance> out;
    out.reserve(w.scene->obstacles.size());
    std::uniform_real_distribution<double> pos(-45.0, 45.0);
    // Warm up, long enough for the lazy grid build (its arrays are allocated then).
    for (int j = 0; j <= options.broadphase_refresh_after; ++j)
      sd.distances(Vec3::Zero(), 3.0, 1.0, out);
    const long before = g_allocations.load();
    double sink = 0.0;
    for (int j = 0; j < 2000; ++j) {
      const Vec3 p(pos(rng), pos(rng), 0.0);
      sd.distances(p, 3.0, 1.0, out);
      sink += sd.minDistance(p, 1.0);
    }
    EXPECT_EQ(g_allocations.load() - before, 0) << "mode " << mode;
    // A new time moves the obstacles and refits the tree: still no allocation expected.
    const long before_move = g_allocations.load();
    for (int j = 0; j < 200; ++j) sd.distances(Vec3::Zero(), 3.0, 1.0 + 0.1 * j, out);
    EXPECT_EQ(g_allocations.load() - before_move, 0) << "mode " << mode;
    EXPECT_TRUE(std::isfinite(sink));
  }
}

}  // namespace
}  // namespace posh::scene
