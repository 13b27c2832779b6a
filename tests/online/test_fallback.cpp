// The step rule's fallback for an infeasible plan (planner parameter `fallback`,
// posh/online/EpisodeSteps.h): evading climbs the predicted clearance, braking holds, and in an
// episode where no plan can be feasible (a wall across the whole workspace sweeps towards the
// robot, the goal behind it) the fallback is engaged once the plan's next step is predicted to
// collide, counted and recorded per step; evading keeps the robot out of the wall, where
// following the plan runs into it (and braking waits for it).
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "posh/ompl_bridge/OmplScene.h"
#include "posh/online/Episode.h"
#include "posh/online/EpisodeSteps.h"
#include "posh/planners/PlannerRegistry.h"
#include "posh/scene/DynamicScene.h"
#include "posh/scene/SceneDistance.h"

namespace {

namespace steps = posh::online::steps;
using Eigen::Vector3d;
using posh::scene::Vec3;

constexpr double kWallSpeed = 0.5;  // [m/s], towards the robot

// 20 m x 20 m, no obstacles yet, a robot of radius 0.3 going to (10, 17), 10 s at dt 0.5.
posh::scene::Scene squareScene(const std::string& name, const Vec3& start, double max_speed) {
  posh::scene::Scene s;
  s.name = name;
  s.workspace.dimension = 2;
  s.workspace.lower = Vec3(0, 0, 0);
  s.workspace.upper = Vec3(20, 20, 0);
  s.robot.radius = 0.3;
  s.robot.max_speed = max_speed;
  s.start = start;
  s.goal = Vec3(10, 17, 0);
  s.horizon.duration = 10.0;
  s.horizon.dt = 0.5;
  return s;
}

// The robot at (10, 3) wants (10, 17); a 20 m x 0.5 m wall at y = 12 moves down at kWallSpeed:
// every path to the goal crosses it.
std::shared_ptr<const posh::scene::Scene> wallScene() {
  posh::scene::Scene s = squareScene("sweeping_wall", Vec3(10, 3, 0), 1.0);
  posh::scene::Obstacle wall;
  wall.name = "wall";
  wall.shape.kind = posh::scene::ShapeKind::Box2D;
  wall.shape.size = Vec3(20.0, 0.5, 0.0);
  wall.center = Vec3(10, 12, 0);
  wall.motion.kind = posh::scene::MotionKind::Bounce;
  wall.motion.velocity = Vec3(0, -kWallSpeed, 0);
  wall.motion.lower = Vec3(10, 0.5, 0);
  wall.motion.upper = Vec3(10, 19.5, 0);
  s.obstacles.push_back(wall);
  return std::make_shared<const posh::scene::Scene>(s);
}

posh::scene::SceneDistance predictedDistance(const posh::scene::DynamicScene& dyn) {
  posh::scene::SceneDistanceOptions o;
  o.poses = posh::scene::SceneDistanceOptions::Poses::Predicted;
  return posh::scene::SceneDistance(dyn, o);
}

TEST(Fallback, EvadingClimbsThePredictedClearanceAndBrakingHolds) {
  const auto scene = wallScene();
  posh::scene::DynamicScene dyn(scene);
  const auto predicted = predictedDistance(dyn);
  const double dt = scene->horizon.dt, v = scene->robot.max_speed;
  const Vector3d at(10, 9, 0);  // 3 m below the wall's centre line
  const steps::Motion evade = steps::evadeMotion(predicted, *scene, at, at, 0.0, dt, v);
  // Straight down, away from the wall, one step at full speed, ending at rest.
  EXPECT_NEAR(evade.target.x(), 10.0, 1e-9);
  EXPECT_NEAR(evade.target.y(), 9.0 - v * dt, 1e-9);
  EXPECT_TRUE(evade.target_velocity.isZero());
  // Its predicted clearance beats holding, which beats walking into the wall at full speed.
  const steps::Motion hold = steps::brakeMotion(at);
  steps::Motion towards = hold;
  towards.target = at + Vector3d(0, v * dt, 0);
  towards.target_velocity = Vector3d(0, v, 0);
  const Vector3d still = Vector3d::Zero();
  const auto clearance = [&](const steps::Motion& m) {
    return steps::predictedClearance(m, predicted, *scene, at, still, 0.0, dt, v, 10);
  };
  // Holding: at 2 dt the wall (half thickness 0.25) is 3 - 2 dt 0.5 = 2.5 m from the centre.
  EXPECT_NEAR(clearance(hold), 3.0 - 2 * dt * kWallSpeed - 0.25 - 0.3, 1e-9);
  EXPECT_GT(clearance(evade), clearance(hold) + 0.5 * v * dt);
  EXPECT_LT(clearance(towards), clearance(hold) - v * dt);
  // 3 m from the wall walking towards it is not predicted to collide yet: the plan is followed.
  EXPECT_GT(clearance(towards), 0.0);
  EXPECT_FALSE(steps::fallbackWins(false, clearance(towards), clearance(hold)));
  // 1.2 m from it, it is: an infeasible plan gives way to the fallback, a feasible one never.
  const Vector3d near(10, 10.8, 0);
  steps::Motion into = steps::brakeMotion(near + Vector3d(0, v * dt, 0));
  into.target_velocity = Vector3d(0, v, 0);
  const double into_clearance =
      steps::predictedClearance(into, predicted, *scene, near, still, 0.0, dt, v, 10);
  const double hold_clearance = steps::predictedClearance(steps::brakeMotion(near), predicted,
                                                          *scene, near, still, 0.0, dt, v, 10);
  EXPECT_LT(into_clearance, 0.0);
  EXPECT_TRUE(steps::fallbackWins(false, into_clearance, hold_clearance));
  EXPECT_FALSE(steps::fallbackWins(true, into_clearance, hold_clearance));
  EXPECT_FALSE(steps::fallbackWins(false, hold_clearance, into_clearance));
  // Next to the workspace edge the ascent stops at the robot radius from it.
  const Vector3d low(10, 0.5, 0);
  const steps::Motion pinned = steps::evadeMotion(predicted, *scene, low, low, 0.0, dt, v);
  EXPECT_NEAR(pinned.target.y(), scene->robot.radius, 1e-9);
}

TEST(Fallback, PlannersReportTheirFallbackParameter) {
  const auto scene = wallScene();
  auto dyn = std::make_shared<posh::scene::DynamicScene>(scene);
  posh::online::EpisodeOptions o;
  o.planner = "GPMP2";
  o.parameters = {{"fallback", "evade"}};
  // Through a whole (short) episode below; here the parsing of the parameter alone.
  for (const auto& [value, expected] :
       std::vector<std::pair<std::string, steps::Fallback>>{{"none", steps::Fallback::None},
                                                            {"brake", steps::Fallback::Brake},
                                                            {"evade", steps::Fallback::Evade},
                                                            {"orca", steps::Fallback::Orca}}) {
    o.parameters["fallback"] = value;
    const auto si = posh::ompl_bridge::makeSpaceInformation(dyn);
    auto planner = posh::planners::allocatePlanner("GPMP2", si);
    posh::planners::applyParameters(*planner, o.parameters);
    EXPECT_EQ(steps::plannerFallback(*planner), expected) << value;
  }
}

posh::online::EpisodeResult wallEpisode(const std::string& fallback) {
  posh::online::EpisodeOptions o;
  o.planner = "GPMP2";
  // Plans to the goal itself, across the wall: a receding-horizon window would end short of it.
  o.parameters = {{"fallback", fallback}, {"window", "0"}};
  o.budget = 0.2;
  return posh::online::runEpisode(wallScene(), o);
}

TEST(Fallback, AnInfeasiblePlanIsNotFollowedIntoTheWall) {
  const auto follow = wallEpisode("none");
  const auto brake = wallEpisode("brake");
  const auto evade = wallEpisode("evade");
  ASSERT_EQ(follow.metrics.steps, 20);
  // Nothing is feasible: every step's plan crosses the wall.
  EXPECT_EQ(follow.metrics.infeasible_steps, follow.metrics.steps);
  EXPECT_EQ(follow.metrics.fallback_steps, 0);
  EXPECT_TRUE(follow.metrics.collided);  // the plan walks into the wall
  for (const auto* r : {&brake, &evade}) {
    // Engaged once the plan's next step runs into the wall, and at every step from then on
    // until the wall is on the robot (a braked robot's: then no motion out-clears the plan).
    double contact = 1e9;
    for (std::size_t i = 0; i < r->executed.size(); ++i) {
      if (r->executed_in_collision[i]) {
        contact = r->executed_times[i];
        break;
      }
    }
    int recorded = 0, first = -1;
    for (std::size_t k = 0; k < r->steps.size(); ++k) {
      const auto& st = r->steps[k];
      recorded += st.fallback ? 1 : 0;
      if (st.fallback && first < 0) first = static_cast<int>(k);
      if (first >= 0 && st.time < contact && r == &brake) {
        EXPECT_TRUE(st.fallback) << "brake, t = " << st.time;
      }
    }
    ASSERT_GE(first, 0);
    EXPECT_GE(r->metrics.fallback_steps, 4);
    EXPECT_EQ(recorded, r->metrics.fallback_steps);
  }
  // Evading is engaged in most steps from its first on (the plan between them leads back up
  // and is followed while its step is predicted clear).
  EXPECT_GE(evade.metrics.fallback_steps, 6);
  // Evading outruns the wall (1 m/s against 0.5 m/s). Holding only waits for it: a moving
  // obstacle runs a braked robot over, which is why evade is the safer fallback.
  EXPECT_FALSE(evade.metrics.collided);
  EXPECT_LT(evade.executed.back().y(), brake.executed.back().y() - 2.0);
  EXPECT_TRUE(brake.metrics.collided);
}

// ORCA's velocity nearest the plan's step: the plan heads up into the wall, the only velocities
// that keep its half-plane lead away from it, so the robot retreats as it comes and is not run
// over; every fallback step is recorded.
TEST(Fallback, OrcaRetreatsFromTheSweepingWall) {
  const auto orca = wallEpisode("orca");
  const auto brake = wallEpisode("brake");
  EXPECT_GE(orca.metrics.fallback_steps, 4);
  int recorded = 0;
  for (const auto& st : orca.steps) recorded += st.fallback ? 1 : 0;
  EXPECT_EQ(recorded, orca.metrics.fallback_steps);
  EXPECT_FALSE(orca.metrics.collided);
  EXPECT_LT(orca.executed.back().y(), brake.executed.back().y() - 2.0);
}

}  // namespace

namespace {

// 20 m x 20 m, a robot of radius 0.3 and 2 m/s at (10, 10) between a disc coming from the left
// (radius 0.5, centre (9, 10), +x at 0.5 m/s, its surface 0.5 m away) and a disc standing on
// the right (radius 0.5, centre (11.1, 10), 0.6 m away): the nearest obstacle's gradient points
// into the standing one.
std::shared_ptr<const posh::scene::Scene> squeezeScene() {
  posh::scene::Scene s = squareScene("squeeze", Vec3(10, 10, 0), 2.0);
  posh::scene::Obstacle coming;
  coming.name = "coming";
  coming.shape.kind = posh::scene::ShapeKind::Circle;
  coming.shape.radius = 0.5;
  coming.center = Vec3(9, 10, 0);
  coming.motion.kind = posh::scene::MotionKind::Bounce;
  coming.motion.velocity = Vec3(0.5, 0, 0);
  coming.motion.lower = Vec3(0.5, 10, 0);
  coming.motion.upper = Vec3(19.5, 10, 0);
  s.obstacles.push_back(coming);
  posh::scene::Obstacle standing = coming;
  standing.name = "standing";
  standing.center = Vec3(11.1, 10, 0);
  standing.motion = posh::scene::MotionSpec{};
  s.obstacles.push_back(standing);
  return std::make_shared<const posh::scene::Scene>(s);
}

}  // namespace

// The ascent climbs away from the nearest disc into the standing one and is still caught by the
// coming one; among the candidates a stopping point off the line clears both. The chosen motion
// is at least as clear as every candidate, each judged independently by predictedClearance.
TEST(Fallback, EvadingAmongCandidatesLeavesASqueezeTheAscentDoesNot) {
  const auto scene = squeezeScene();
  posh::scene::DynamicScene dyn(scene);
  const auto predicted = predictedDistance(dyn);
  const double dt = scene->horizon.dt, v = scene->robot.max_speed;
  const Vector3d at(10, 10, 0), still = Vector3d::Zero();
  const auto clearance = [&](const steps::Motion& m) {
    return steps::predictedClearance(m, predicted, *scene, at, still, 0.0, dt, v, 10);
  };
  const steps::Motion ascent = steps::evadeMotion(predicted, *scene, at, at, 0.0, dt, v);
  EXPECT_LT(clearance(ascent), 0.0);
  // No directions: the ascent itself.
  const steps::Motion alone =
      steps::evadeAmong(predicted, *scene, at, at, still, 0.0, dt, v, 10, 0);
  EXPECT_EQ(alone.target, ascent.target);
  const steps::Motion chosen =
      steps::evadeAmong(predicted, *scene, at, at, still, 0.0, dt, v, 10, 16);
  EXPECT_GT(clearance(chosen), 0.0);
  EXPECT_TRUE(chosen.target_velocity.isZero());
  EXPECT_LE((chosen.target - at).norm(), v * dt + 1e-9);
  EXPECT_GE(clearance(chosen), clearance(steps::brakeMotion(at)));
  for (const double reach : {0.5 * v * dt, v * dt}) {
    for (int k = 0; k < 16; ++k) {
      const double a = 2.0 * M_PI * k / 16;
      const steps::Motion m =
          steps::brakeMotion(at + Vector3d(reach * std::cos(a), reach * std::sin(a), 0));
      EXPECT_GE(clearance(chosen), clearance(m)) << reach << " " << k;
    }
  }
}

// fallback_margin: a step predicted to pass 5 cm from an obstacle is replaced by a clearer
// fallback with a margin of 0.1 m, and followed without one; a feasible plan never is.
TEST(Fallback, TheMarginLetsTheFallbackReplaceAStepThatOnlyGrazes) {
  EXPECT_FALSE(steps::fallbackWins(false, 0.05, 0.5));
  EXPECT_FALSE(steps::fallbackWins(false, 0.05, 0.5, 0.0));
  EXPECT_TRUE(steps::fallbackWins(false, 0.05, 0.5, 0.1));
  EXPECT_FALSE(steps::fallbackWins(true, 0.05, 0.5, 0.1));
  EXPECT_FALSE(steps::fallbackWins(false, 0.05, 0.04, 0.1));  // the fallback is no clearer
  EXPECT_FALSE(steps::fallbackWins(false, 0.15, 0.5, 0.1));
}
