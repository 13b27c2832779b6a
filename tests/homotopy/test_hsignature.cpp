// H-signature word building and reduction (docs/design.md §6).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "posh/homotopy/HSignature.h"

using namespace posh::homotopy;
using Eigen::Vector2d;

namespace {
std::vector<Vector2d> circle(const Vector2d& c, double r, double from, double to, int n) {
  std::vector<Vector2d> pts;
  for (int i = 0; i <= n; ++i) {
    const double a = from + (to - from) * i / n;
    pts.push_back(c + r * Vector2d(std::cos(a), std::sin(a)));
  }
  return pts;
}
}  // namespace

TEST(HSignature, ReductionCancelsAdjacentInversePairs) {
  const Word w = {{1, 1}, {2, 1}, {2, -1}, {1, -1}, {3, -1}};
  EXPECT_EQ(reduce(w), (Word{{3, -1}}));
  EXPECT_TRUE(reduce({{0, 1}, {0, -1}, {0, 1}, {0, -1}}).empty());
  // Same obstacle, same direction: nothing cancels.
  EXPECT_EQ(reduce({{0, 1}, {0, 1}}).size(), 2u);
  // Different obstacles do not cancel.
  EXPECT_EQ(reduce({{0, 1}, {1, -1}}).size(), 2u);
  EXPECT_EQ(toString({{3, 1}, {1, -1}}), "t3 t1'");
  EXPECT_EQ(toString({}), "e");
}

TEST(HSignature, PassingAboveOrBelowAnObstacleDiffers) {
  const std::vector<Vector2d> obstacles = {{5, 5}};
  const Word above = signature({{0, 5}, {5, 8}, {10, 5}}, obstacles);
  const Word below = signature({{0, 5}, {5, 2}, {10, 5}}, obstacles);
  EXPECT_EQ(above, (Word{{0, 1}}));  // crosses the upward ray left to right
  EXPECT_TRUE(below.empty());
  EXPECT_NE(above, below);
}

TEST(HSignature, ALoopAroundAnObstacleAddsOneLetter) {
  const Vector2d c(0, 0);
  // Start to the right, loop once counter-clockwise: crosses the ray right-to-left once.
  const Word once = signature(circle(c, 2, 0, 2 * M_PI, 64), {c});
  EXPECT_EQ(once, (Word{{0, -1}}));
  // Twice around: two letters, which do not cancel.
  EXPECT_EQ(signature(circle(c, 2, 0, 4 * M_PI, 128), {c}), (Word{{0, -1}, {0, -1}}));
  // Around and back (clockwise) cancels.
  auto there = circle(c, 2, 0, 2 * M_PI, 64);
  auto back = circle(c, 2, 2 * M_PI, 0, 64);
  there.insert(there.end(), back.begin() + 1, back.end());
  EXPECT_TRUE(signature(there, {c}).empty());
}

TEST(HSignature, PathsThatDifferOnlyByCancellingCrossingsAreEqual) {
  const std::vector<Vector2d> obstacles = {{5, 5}, {8, 3}};
  const auto direct = signature({{0, 0}, {10, 0}}, obstacles);
  // A detour that crosses obstacle 0's ray, turns back and recrosses it, then continues below.
  const auto detour =
      signature({{0, 0}, {4, 7}, {6, 7}, {6, 8}, {4, 8}, {4, 0}, {10, 0}}, obstacles);
  EXPECT_EQ(direct, detour);
  EXPECT_TRUE(direct.empty());
}

TEST(HSignature, CrossingOrderFollowsThePath) {
  const std::vector<Vector2d> obstacles = {{2, 0}, {4, 0}, {6, 0}};
  EXPECT_EQ(signature({{0, 1}, {8, 1}}, obstacles), (Word{{0, 1}, {1, 1}, {2, 1}}));
  EXPECT_EQ(signature({{8, 1}, {0, 1}}, obstacles), (Word{{2, -1}, {1, -1}, {0, -1}}));
}

TEST(HSignature, TouchingARayWithoutCrossingAddsNothing) {
  // The path runs to the ray's line and back to the same side.
  EXPECT_TRUE(signature({{0, 5}, {5, 5}, {0, 6}}, {{5, 0}}).empty());
  // Ending exactly on the line counts as the right side, consistently.
  EXPECT_EQ(signature({{0, 5}, {5, 5}, {6, 5}}, {{5, 0}}), (Word{{0, 1}}));
}

// The episode's switch test (online/Episode.cpp, HomotopyTracker) compares two paths that share
// an executed prefix by their tails alone: words are reduced words of a free group, so
// w(P X) == w(P Y) exactly when w(X) == w(Y), X and Y the polylines from the prefix's last
// point. Checked against the full words on random wandering prefixes (which cross many rays
// and leave letters that the tails can cancel) and tails that are often equal in class.
TEST(HSignature, PathsWithACommonPrefixCompareByTheirTails) {
  std::mt19937_64 rng(61);
  std::uniform_real_distribution<double> u(-10.0, 10.0), step(-3.0, 3.0);
  int equal = 0, different = 0;
  for (int trial = 0; trial < 400; ++trial) {
    std::vector<Vector2d> centres;
    for (int k = 0; k < 12; ++k) centres.emplace_back(u(rng), u(rng));
    std::vector<Vector2d> prefix{Vector2d(u(rng), u(rng))};
    for (int k = 0; k < 30; ++k) prefix.push_back(prefix.back() + Vector2d(step(rng), step(rng)));
    const Vector2d goal(u(rng), u(rng));
    // Two tails from the prefix's end to the goal; every other trial the second is the first
    // nudged, so that equal classes are common.
    const auto tail = [&](int points) {
      std::vector<Vector2d> t{prefix.back()};
      for (int k = 0; k < points; ++k) t.push_back(t.back() + Vector2d(step(rng), step(rng)));
      t.push_back(goal);
      return t;
    };
    const std::vector<Vector2d> x = tail(6);
    std::vector<Vector2d> y = trial % 2 == 0 ? x : tail(6);
    if (trial % 2 == 0) {
      for (std::size_t k = 1; k + 1 < y.size(); ++k) y[k] += Vector2d(0.05 * step(rng), 0.0);
    }
    std::vector<Vector2d> px = prefix, py = prefix;
    px.insert(px.end(), x.begin() + 1, x.end());
    py.insert(py.end(), y.begin() + 1, y.end());
    const bool full_equal = signature(px, centres) == signature(py, centres);
    EXPECT_EQ(full_equal, signature(x, centres) == signature(y, centres)) << "trial " << trial;
    (full_equal ? equal : different) += 1;
  }
  EXPECT_GT(equal, 50);  // both outcomes occur
  EXPECT_GT(different, 50);
}
