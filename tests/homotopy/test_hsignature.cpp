// H-signature word building and reduction (docs/design.md §6).
#include <gtest/gtest.h>

#include <cmath>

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
