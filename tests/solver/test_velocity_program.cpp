// ORCA's velocity program and half-planes against independent computations: a brute-force
// grid over the speed disc, and the closest approach of two discs at constant velocities.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "posh/solver/VelocityProgram.h"

namespace {

using Eigen::Vector2d;
using posh::solver::HalfPlane;
using posh::solver::nearestVelocity;
using posh::solver::orcaHalfPlane;

HalfPlane plane(const Vector2d& point, double angle) {
  HalfPlane h;
  h.point = point;
  h.normal = Vector2d(std::cos(angle), std::sin(angle));
  return h;
}

double worstViolation(const std::vector<HalfPlane>& planes, std::size_t from, const Vector2d& v) {
  double worst = 0.0;
  for (std::size_t i = from; i < planes.size(); ++i) {
    worst = std::max(worst, (planes[i].point - v).dot(planes[i].normal));
  }
  return worst;
}

// Closest distance of a disc at p moving at -v relative to the robot over [0, horizon].
double closestApproach(const Vector2d& p, const Vector2d& v, double horizon) {
  const double v2 = v.squaredNorm();
  const double t = v2 > 0.0 ? std::clamp(p.dot(v) / v2, 0.0, horizon) : 0.0;
  return (p - v * t).norm();
}

TEST(VelocityProgram, UnconstrainedIsThePreferredVelocityClippedToTheSpeed) {
  const auto inside = nearestVelocity({}, 0, Vector2d(0.3, -0.4), 1.0);
  EXPECT_TRUE(inside.feasible);
  EXPECT_NEAR((inside.velocity - Vector2d(0.3, -0.4)).norm(), 0.0, 1e-12);
  const auto clipped = nearestVelocity({}, 0, Vector2d(3.0, 4.0), 1.0);
  EXPECT_NEAR((clipped.velocity - Vector2d(0.6, 0.8)).norm(), 0.0, 1e-12);
  // One plane through the preferred velocity's side: the projection onto its line.
  const auto projected =
      nearestVelocity({plane(Vector2d(0.0, 0.2), M_PI / 2)}, 0, Vector2d(0.5, -0.5), 2.0);
  EXPECT_TRUE(projected.feasible);
  EXPECT_NEAR((projected.velocity - Vector2d(0.5, 0.2)).norm(), 0.0, 1e-12);
}

// Random programs: the velocity is feasible and no grid velocity that is feasible is nearer the
// preferred one; when nothing is feasible, no grid velocity violates the worst plane less.
TEST(VelocityProgram, MatchesABruteForceGridOverTheSpeedDisc) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), angle(0.0, 2.0 * M_PI);
  const double max_speed = 1.5;
  const int cells = 300;
  const double h = 2.0 * max_speed / cells;
  int feasible_cases = 0, infeasible_cases = 0;
  for (int trial = 0; trial < 60; ++trial) {
    std::vector<HalfPlane> planes;
    const int count = 1 + trial % 7;
    for (int i = 0; i < count; ++i) {
      planes.push_back(plane(Vector2d(unit(rng), unit(rng)) * max_speed, angle(rng)));
    }
    const Vector2d preferred = Vector2d(unit(rng), unit(rng)) * 2.0 * max_speed;
    const auto choice = nearestVelocity(planes, 0, preferred, max_speed);
    ASSERT_LE(choice.velocity.norm(), max_speed + 1e-9);
    double best_distance = std::numeric_limits<double>::infinity();
    double least_violation = std::numeric_limits<double>::infinity();
    for (int i = 0; i <= cells; ++i) {
      for (int j = 0; j <= cells; ++j) {
        const Vector2d v(-max_speed + i * h, -max_speed + j * h);
        if (v.norm() > max_speed) continue;
        const double violated = worstViolation(planes, 0, v);
        least_violation = std::min(least_violation, violated);
        if (violated <= 0.0) best_distance = std::min(best_distance, (v - preferred).norm());
      }
    }
    if (choice.feasible) {
      ++feasible_cases;
      EXPECT_LE(worstViolation(planes, 0, choice.velocity), 1e-9) << "trial " << trial;
      EXPECT_LE((choice.velocity - preferred).norm(), best_distance + 1e-9) << "trial " << trial;
    } else {
      ++infeasible_cases;
      // The grid holds a velocity within h / sqrt(2) of any other; violations are 1-Lipschitz.
      EXPECT_GT(least_violation, -1e-12) << "trial " << trial << ": the grid found a velocity";
      EXPECT_NEAR(choice.violation, least_violation, h) << "trial " << trial;
      EXPECT_LE(worstViolation(planes, 0, choice.velocity), choice.violation + 1e-9);
    }
  }
  EXPECT_GT(feasible_cases, 10);
  EXPECT_GT(infeasible_cases, 5);
}

TEST(VelocityProgram, KeepsTheHardPlanesWhileTheSoftOnesConflict) {
  // Hard: v.x <= 0.2. Soft: v.y >= 0.5 and v.y <= -0.5 conflict by 1 m/s, split evenly.
  const std::vector<HalfPlane> planes = {plane(Vector2d(0.2, 0.0), M_PI),
                                         plane(Vector2d(0.0, 0.5), M_PI / 2),
                                         plane(Vector2d(0.0, -0.5), -M_PI / 2)};
  const auto choice = nearestVelocity(planes, 1, Vector2d(1.0, 0.0), 1.0);
  EXPECT_FALSE(choice.feasible);
  EXPECT_NEAR(choice.violation, 0.5, 1e-9);
  EXPECT_NEAR(choice.velocity.y(), 0.0, 1e-6);
  EXPECT_LE(choice.velocity.x(), 0.2 + 1e-9);
  EXPECT_NEAR(choice.velocity.x(), 0.2, 1e-6);  // nearest the preferred velocity
  // Hard planes that alone admit nothing (v.x >= 2 in a 1 m/s disc) are relaxed with the rest.
  const auto none = nearestVelocity({plane(Vector2d(2.0, 0.0), 0.0)}, 1, Vector2d(0, 0), 1.0);
  EXPECT_FALSE(none.feasible);
  EXPECT_NEAR(none.violation, 1.0, 1e-9);
  EXPECT_NEAR((none.velocity - Vector2d(1.0, 0.0)).norm(), 0.0, 1e-6);
}

// With full responsibility the half-plane is the velocity obstacle's tangent: velocities in it
// keep the discs apart for the horizon, its boundary point grazes, a little past it collides.
TEST(OrcaHalfPlane, IsTheTangentOfTheTruncatedVelocityObstacle) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), positive(0.2, 1.0);
  int cap = 0, leg = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const double radius = 0.3 + positive(rng);
    Vector2d p(unit(rng), unit(rng));
    p = p.normalized() * (radius * (1.05 + 4.0 * positive(rng)));
    const Vector2d own = Vector2d(unit(rng), unit(rng)) * 2.0;
    const Vector2d other = Vector2d(unit(rng), unit(rng));
    const double horizon = 0.5 + 3.0 * positive(rng);
    const HalfPlane h = orcaHalfPlane(p, own, other, radius, horizon, 0.5, 1.0);
    ASSERT_NEAR(h.normal.norm(), 1.0, 1e-12);
    const double graze = closestApproach(p, h.point - other, horizon);
    EXPECT_NEAR(graze, radius, 1e-7) << "trial " << trial;
    const Vector2d relative = h.point - other;
    (closestApproach(p, relative, 1e9) < radius - 1e-9 ? cap : leg)++;
    EXPECT_LT(closestApproach(p, h.point - 1e-4 * h.normal - other, horizon), radius)
        << "trial " << trial;
    const Vector2d along(-h.normal.y(), h.normal.x());
    for (int k = 0; k < 20; ++k) {
      const Vector2d v = h.point + 3.0 * positive(rng) * along * unit(rng) +
                         (k == 0 ? 0.0 : 2.0 * positive(rng)) * h.normal;
      EXPECT_GE(closestApproach(p, v - other, horizon), radius - 1e-9) << "trial " << trial;
    }
  }
  EXPECT_GT(cap, 20);  // both parts of the boundary were met
  EXPECT_GT(leg, 20);
}

TEST(OrcaHalfPlane, OverlappingDiscsSeparateWithinOneStep) {
  const Vector2d p(0.3, 0.1);  // combined radius 1: overlapping
  const double step = 0.5;
  const HalfPlane h = orcaHalfPlane(p, Vector2d(0.2, 0.0), Vector2d::Zero(), 1.0, 3.0, step, 1.0);
  for (double s : {0.0, 0.5, 2.0}) {
    const Vector2d v = h.point + s * h.normal;
    EXPECT_GE((p - v * step).norm(), 1.0 - 1e-9);
  }
  // Half the responsibility moves the plane half way: the robot leaves the rest to the other.
  const HalfPlane half =
      orcaHalfPlane(p, Vector2d(0.2, 0.0), Vector2d::Zero(), 1.0, 3.0, step, 0.5);
  EXPECT_NEAR((half.point - Vector2d(0.2, 0.0)).norm(), 0.5 * (h.point - Vector2d(0.2, 0.0)).norm(),
              1e-12);
}

}  // namespace
