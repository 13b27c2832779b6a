// Prediction from the observed history (scene::observedMotion, SceneDistanceOptions::
// history_window): against a straight walk recorded with noise, the least-squares velocity over
// a window is far closer to the true velocity than the last two samples'; it equals an
// independent least-squares fit; it never reads a sample after the scene's time; window 0 is
// the constant-velocity prediction of DynamicScene; and SceneDistance's predicted poses follow it.

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "posh/scene/DynamicScene.h"
#include "posh/scene/Scene.h"
#include "posh/scene/SceneDistance.h"

namespace posh::scene {
namespace {

constexpr double kPeriod = 0.4;  // [s], the ETH / UCY annotation period
const Vec3 kOrigin(2.0, 3.0, 0.0);
const Vec3 kVelocity(1.2, -0.5, 0.0);  // [m/s]

// One person walking at kVelocity from kOrigin, recorded every kPeriod with Gaussian noise of
// `sigma` [m] per axis, over 20 s.
Scene walkScene(double sigma, std::uint64_t seed) {
  Scene s;
  s.name = "walk";
  s.workspace.dimension = 2;
  s.workspace.lower = Vec3(-50, -50, 0);
  s.workspace.upper = Vec3(50, 50, 0);
  s.robot.radius = 0.3;
  s.start = Vec3(-40, -40, 0);
  s.goal = Vec3(40, 40, 0);
  s.horizon.duration = 20.0;
  s.horizon.dt = 0.5;
  Obstacle o;
  o.name = "walker";
  o.shape.kind = ShapeKind::Circle;
  o.shape.radius = 0.25;
  o.motion.kind = MotionKind::Track;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  for (int k = 0; k * kPeriod <= 20.0 + 1e-9; ++k) {
    const double t = k * kPeriod;
    o.motion.times.push_back(t);
    o.motion.points.push_back(kOrigin + kVelocity * t + Vec3(noise(rng), noise(rng), 0.0));
  }
  o.motion.present_from = o.motion.times.front();
  o.motion.present_until = o.motion.times.back();
  s.obstacles.push_back(o);
  return s;
}

// Independent least squares: [1 t] [a; v] = p over the samples in [now - window, now].
Vec3 referenceSlope(const MotionSpec& m, double now, double window) {
  std::vector<int> used;
  for (std::size_t k = 0; k < m.times.size(); ++k) {
    if (m.times[k] <= now && m.times[k] >= now - window) used.push_back(static_cast<int>(k));
  }
  Eigen::MatrixXd A(used.size(), 2);
  Eigen::MatrixXd b(used.size(), 3);
  for (std::size_t r = 0; r < used.size(); ++r) {
    A(r, 0) = 1.0;
    A(r, 1) = m.times[used[r]];
    b.row(r) = m.points[used[r]].transpose();
  }
  const Eigen::MatrixXd x = A.colPivHouseholderQr().solve(b);
  return x.row(1).transpose();
}

TEST(ObservedMotion, AWindowedFitEstimatesANoisyWalkFarBetterThanTheLastTwoSamples) {
  const auto scene = std::make_shared<const Scene>(walkScene(0.05, 7));
  DynamicScene dyn(scene);
  double fit_sq = 0.0, last_sq = 0.0;
  int n = 0;
  // Query times between and on samples, from 5 s (a full 4 s window behind) to 19.5 s.
  for (double now = 5.0; now <= 19.5 + 1e-9; now += 0.5) {
    while (dyn.time() < now - 1e-9) dyn.advance(0.5);
    const ObservedMotion fit = observedMotion(dyn, 0, 4.0);
    const ObservedMotion last = observedMotion(dyn, 0, 0.0);
    EXPECT_LT((fit.velocity - referenceSlope(scene->obstacles[0].motion, dyn.time(), 4.0)).norm(),
              1e-9)
        << "t = " << now;
    fit_sq += (fit.velocity - kVelocity).squaredNorm();
    last_sq += (last.velocity - kVelocity).squaredNorm();
    ++n;
    // Anchored at the last sample at or before now.
    EXPECT_LE(fit.anchor_time, dyn.time());
    EXPECT_GT(fit.anchor_time, dyn.time() - kPeriod - 1e-9);
  }
  const double fit_rms = std::sqrt(fit_sq / n), last_rms = std::sqrt(last_sq / n);
  // Noise 0.05 m: the two-sample velocity errs by about sqrt(2) 0.05 / 0.4 = 0.18 m/s per axis,
  // the 11-sample fit over 4 s by about 0.05 sqrt(12 / (11 4^2)) = 0.015 m/s.
  EXPECT_GT(last_rms, 0.1);
  EXPECT_LT(fit_rms, 0.05);
  EXPECT_LT(fit_rms, 0.3 * last_rms);
}

TEST(ObservedMotion, NeverReadsAFutureSample) {
  Scene a = walkScene(0.05, 11);
  Scene b = a;
  // Change every sample after 8 s in b.
  auto& m = b.obstacles[0].motion;
  for (std::size_t k = 0; k < m.times.size(); ++k) {
    if (m.times[k] > 8.0) m.points[k] += Vec3(5.0, -3.0, 0.0);
  }
  DynamicScene da(std::make_shared<const Scene>(a)), db(std::make_shared<const Scene>(b));
  for (int k = 0; k < 16; ++k) {  // to t = 8 s
    da.advance(0.5);
    db.advance(0.5);
  }
  const ObservedMotion ma = observedMotion(da, 0, 3.0), mb = observedMotion(db, 0, 3.0);
  EXPECT_EQ(ma.velocity, mb.velocity);
  EXPECT_EQ(ma.anchor, mb.anchor);
  EXPECT_EQ(ma.at(12.0), mb.at(12.0));
}

TEST(ObservedMotion, WindowZeroIsTheConstantVelocityPredictionAndComputedMotionsFitExactly) {
  const auto scene = std::make_shared<const Scene>(walkScene(0.05, 3));
  DynamicScene dyn(scene);
  for (int k = 0; k < 13; ++k) dyn.advance(0.5);
  for (const double t : {6.5, 8.0, 12.25}) {
    EXPECT_LT((observedMotion(dyn, 0, 0.0).at(t) - dyn.predictedPosition(0, t)).norm(), 1e-12);
  }
  // A computed motion at constant velocity: the fit over positions every horizon dt is exact.
  Scene s = walkScene(0.0, 1);
  Obstacle& o = s.obstacles[0];
  o.motion = MotionSpec();
  o.motion.kind = MotionKind::Bounce;
  o.motion.velocity = kVelocity;
  o.motion.lower = Vec3(-45, -45, 0);
  o.motion.upper = Vec3(45, 45, 0);
  o.center = kOrigin;
  DynamicScene mover(std::make_shared<const Scene>(s));
  for (int k = 0; k < 6; ++k) mover.advance(0.5);
  const ObservedMotion fit = observedMotion(mover, 0, 2.0);
  EXPECT_LT((fit.velocity - kVelocity).norm(), 1e-9);
  EXPECT_LT((fit.anchor - mover.position(0, 3.0)).norm(), 1e-12);
  EXPECT_THROW(observedMotion(mover, 1, 2.0), std::out_of_range);
}

TEST(ObservedMotion, SceneDistanceQueriesThePredictionOfTheFit) {
  const auto scene = std::make_shared<const Scene>(walkScene(0.05, 5));
  DynamicScene dyn(scene);
  for (int k = 0; k < 20; ++k) dyn.advance(0.5);  // t = 10 s
  SceneDistanceOptions options;
  options.poses = SceneDistanceOptions::Poses::Predicted;
  options.history_window = 4.0;
  const SceneDistance predicted(dyn, options);
  const ObservedMotion fit = observedMotion(dyn, 0, 4.0);
  const double t = 15.0;
  const Vec3 c = fit.at(t);
  const Vec3 p = c + Vec3(3.0, 4.0, 0.0);  // 5 m from the predicted centre
  EXPECT_NEAR(predicted.minDistance(p, t), 5.0 - 0.25, 1e-9);
  // The same through prepared times (the optimiser's path).
  predicted.prepareTimes({t, t + 0.5}, 1.0);
  std::vector<distance::ObstacleDistance> out;
  predicted.distances(c + Vec3(0.5, 0.0, 0.0), 1.0, t, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].distance, 0.25, 1e-9);
  options.history_window = -1.0;
  EXPECT_THROW(SceneDistance(dyn, options), std::invalid_argument);
}

}  // namespace
}  // namespace posh::scene
