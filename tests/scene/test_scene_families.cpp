// The passage and crossing families: every seed gives a valid scene that survives a YAML round
// trip, the same seed the same scene, and no obstacle ever comes near the start or the goal.

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "posh/scene/DynamicScene.h"
#include "posh/scene/SceneDistance.h"
#include "posh/scene/SceneFamilies.h"
#include "posh/scene/SceneLoader.h"

namespace posh::scene {
namespace {

// Smallest clearance (distance minus robot radius) of `p` over the horizon, every 0.25 s.
double clearanceOverHorizon(const Scene& s, const Vec3& p) {
  auto shared = std::make_shared<const Scene>(s);
  const DynamicScene dyn(shared, 3);
  const SceneDistance distance(dyn);
  double worst = 1e300;
  for (double t = 0.0; t <= s.horizon.duration; t += 0.25) {
    worst = std::min(worst, distance.minDistance(p, t) - s.robot.radius);
  }
  return worst;
}

TEST(SceneFamilies, EverySeedValidatesRoundTripsAndKeepsStartAndGoalClear) {
  for (const std::string family : {"passage", "crossing"}) {
    std::set<std::string> texts;
    for (std::uint64_t seed = 0; seed < 25; ++seed) {
      const Scene s = generateFamilyScene(family, seed);
      EXPECT_NO_THROW(validateScene(s)) << family << " " << seed;
      const std::string yaml = toYaml(s);
      EXPECT_EQ(toYaml(generateFamilyScene(family, seed)), yaml) << "not deterministic";
      texts.insert(yaml);
      // The file reads back as the same scene (angles to rounding: they are written as
      // atan2 of the rotation matrix).
      const Scene back = parseScene(yaml, family);
      ASSERT_EQ(back.obstacles.size(), s.obstacles.size());
      for (std::size_t i = 0; i < s.obstacles.size(); ++i) {
        EXPECT_EQ(back.obstacles[i].name, s.obstacles[i].name);
        EXPECT_EQ(back.obstacles[i].center, s.obstacles[i].center);
        EXPECT_LT((back.obstacles[i].rotation - s.obstacles[i].rotation).norm(), 1e-12);
      }
      EXPECT_GT(clearanceOverHorizon(s, s.start), 1.0) << family << " " << seed;
      EXPECT_GT(clearanceOverHorizon(s, s.goal), 1.0) << family << " " << seed;
      EXPECT_EQ(s.name, family + "_" + (seed < 10 ? "0" : "") + std::to_string(seed));
    }
    EXPECT_EQ(texts.size(), 25u) << family << ": seeds must give different scenes";
  }
}

TEST(SceneFamilies, PassagesHaveOneOrTwoWallsWithOneToThreeGapsAndOneOrTwoGuards) {
  for (std::uint64_t seed = 0; seed < 40; ++seed) {
    const Scene s = generatePassage(seed);
    int guards = 0;
    std::set<char> walls;
    int pieces = 0;
    for (const Obstacle& o : s.obstacles) {
      if (o.name.rfind("guard", 0) == 0) {
        ++guards;
        EXPECT_EQ(o.motion.kind, MotionKind::Waypoints);
        EXPECT_GE(o.motion.speed, 0.5);
        EXPECT_LE(o.motion.speed, 2.0);
      } else {
        ASSERT_EQ(o.name.rfind("wall", 0), 0u) << o.name;
        walls.insert(o.name[4]);
        ++pieces;
        EXPECT_FALSE(o.isMoving());
      }
    }
    EXPECT_GE(guards, 1);
    EXPECT_LE(guards, 2);
    ASSERT_GE(walls.size(), 1u);
    ASSERT_LE(walls.size(), 2u);
    // n gaps split a wall into n + 1 pieces.
    EXPECT_GE(pieces, 2 * static_cast<int>(walls.size()));
    EXPECT_LE(pieces, 4 * static_cast<int>(walls.size()));
  }
}

TEST(SceneFamilies, CrossingObstaclesMoveAcrossTheCorridor) {
  for (std::uint64_t seed = 0; seed < 25; ++seed) {
    const Scene s = generateCrossing(seed);
    EXPECT_GE(s.obstacles.size(), 6u);
    EXPECT_LE(s.obstacles.size(), 12u);
    for (const Obstacle& o : s.obstacles) {
      ASSERT_EQ(o.motion.kind, MotionKind::Bounce);
      // Mostly sideways: |vx| >= |vy| within rounding, and at least 0.5 m/s across.
      EXPECT_GE(std::abs(o.motion.velocity.x()), std::abs(o.motion.velocity.y()) - 0.02);
      EXPECT_GE(std::abs(o.motion.velocity.x()), 0.5);
    }
  }
  EXPECT_THROW(generateFamilyScene("maze", 1), std::invalid_argument);
}

}  // namespace
}  // namespace posh::scene
