// The online loop on real scenes: POSH against OMPL's RRTXstatic replanning in the same world,
// determinism given the run index, and the metrics being filled in.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include <ompl/util/Console.h>

#include "TestTime.h"
#include "posh/online/Episode.h"
#include "posh/scene/SceneFamilies.h"
#include "posh/scene/SceneLoader.h"

using posh::online::EpisodeOptions;
using posh::online::EpisodeResult;
using posh::online::runEpisode;

namespace {

std::shared_ptr<const posh::scene::Scene> narrowPassage() {
  return std::make_shared<const posh::scene::Scene>(
      posh::scene::loadScene(std::string(POSH_SOURCE_DIR) + "/scenes/narrow_passage.yaml"));
}

void expectMetricsComputed(const EpisodeResult& r) {
  const auto& m = r.metrics;
  EXPECT_EQ(m.steps, 30);
  EXPECT_TRUE(std::isfinite(m.distance));
  EXPECT_GT(m.distance, 0.0);
  EXPECT_GE(m.collision_intensity, 0.0);
  EXPECT_LE(m.collision_intensity, 100.0);
  // The counts are those of the step records (a counter that misses or double-counts a step
  // fails here); the first step has no previous signature to switch from.
  int switches = 0;
  for (std::size_t k = 0; k < r.steps.size(); ++k) {
    if (!r.steps[k].homotopy_switch) continue;
    ++switches;
    EXPECT_GT(k, 0u) << "the first step cannot be a switch";
  }
  EXPECT_EQ(m.homotopy_switches, switches);
  EXPECT_GT(m.time_first_ms, 0.0);
  EXPECT_GT(m.time_step_median_ms, 0.0);
  EXPECT_GE(m.time_step_p95_ms, m.time_step_median_ms);
  EXPECT_TRUE(std::isfinite(m.min_clearance));
  int infeasible = 0;
  for (const auto& step : r.steps) infeasible += step.plan_feasible ? 0 : 1;
  EXPECT_EQ(m.infeasible_steps, infeasible);
  EXPECT_EQ(m.collided, m.collision_intensity > 0.0);
  EXPECT_EQ(m.success, m.reached_goal && !m.collided);
  EXPECT_EQ(m.reached_goal, m.final_goal_distance <= 0.5);
  if (m.reached_goal) {
    EXPECT_GT(m.time_to_goal, 0.0);
  }
  // 10 samples per step plus the final point.
  EXPECT_EQ(r.executed.size(), 301u);
  EXPECT_EQ(r.steps.size(), 30u);
  int collisions = 0;
  for (char c : r.executed_in_collision) collisions += c;
  EXPECT_NEAR(m.collision_intensity, 100.0 * collisions / 301.0, 1e-9);
}

}  // namespace

TEST(Online, PoshDoesAtLeastAsWellAsRRTXstaticInTheNarrowPassage) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  const auto scene = narrowPassage();
  int posh_successes = 0, rrtx_successes = 0;
  for (std::uint64_t run = 0; run < 2; ++run) {
    EpisodeOptions o;
    o.run = run;
    o.budget = posh::test::planningBudget(0.1);
    o.planner = "POSH";
    const EpisodeResult posh = runEpisode(scene, o);
    expectMetricsComputed(posh);
    posh_successes += posh.metrics.success ? 1 : 0;
    o.planner = "RRTXstatic";
    const EpisodeResult rrtx = runEpisode(scene, o);
    expectMetricsComputed(rrtx);
    rrtx_successes += rrtx.metrics.success ? 1 : 0;
  }
  // POSH must succeed at all (0 >= 0 would pass with both failing) and not trail RRTXstatic.
  EXPECT_GE(posh_successes, 1);
  EXPECT_GE(posh_successes, rrtx_successes);
}

// Passage family seed 10, run 0: every plan of the first seconds meets a guard's prediction, and
// the cheapest of them took a cross edge over the speed limit that jumps the lower wall between
// its check points. The robot followed it into the dead end behind the wall and stayed there to
// the horizon. A path whose collisions are predictions now ranks above one that is not proven
// clear of the walls (graph::bestPath), and the robot takes the gap.
TEST(Online, PoshDoesNotFollowAPathOverAWallIntoADeadEnd) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  const auto scene =
      std::make_shared<const posh::scene::Scene>(posh::scene::generateFamilyScene("passage", 10));
  EpisodeOptions o;
  o.run = 0;
  o.budget = posh::test::planningBudget(0.5);
  o.planner = "POSH";
  const EpisodeResult r = runEpisode(scene, o);
  EXPECT_TRUE(r.metrics.success) << "final goal distance " << r.metrics.final_goal_distance;
  EXPECT_FALSE(r.metrics.collided);
}

// A start inside an obstacle used to give 30 steps of "the start state is invalid", one error
// line each, and a normal result: now one error before the first step, for every planner.
TEST(Online, AStartInCollisionIsOneErrorBeforeTheFirstStep) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  const auto scene = std::make_shared<const posh::scene::Scene>(posh::scene::parseScene(
      "name: blocked_start\nworkspace: {dimension: 2, lower: [0, 0], upper: [20, 20]}\n"
      "robot: {radius: 0.5, max_speed: 2}\nstart: [10, 10]\ngoal: [18, 18]\n"
      "horizon: {duration: 15, dt: 0.5}\n"
      "obstacles:\n  - {name: rock, shape: circle, radius: 1, center: [10.5, 10]}\n",
      "blocked_start.yaml"));
  for (const std::string planner : {"POSH", "GPMP2", "RRTConnect"}) {
    SCOPED_TRACE(planner);
    EpisodeOptions o;
    o.planner = planner;
    try {
      runEpisode(scene, o);
      ADD_FAILURE() << "no error";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("the start is in collision at t = 0"), std::string::npos)
          << e.what();
    }
  }
}

TEST(Online, GraphPlannerEpisodesAreDeterministicGivenTheRun) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  const auto scene = narrowPassage();
  EpisodeOptions o;
  o.run = 3;
  o.planner = "GPMP2";
  const EpisodeResult a = runEpisode(scene, o);
  const EpisodeResult b = runEpisode(scene, o);
  ASSERT_EQ(a.executed.size(), b.executed.size());
  for (std::size_t i = 0; i < a.executed.size(); ++i) EXPECT_EQ(a.executed[i], b.executed[i]);
  o.run = 4;
  const EpisodeResult c = runEpisode(scene, o);
  EXPECT_NE(a.executed.back(), c.executed.back());  // other noise
}

TEST(Online, RejectsUnknownPlannersAndParameters) {
  const auto scene = narrowPassage();
  EpisodeOptions o;
  o.planner = "NoSuchPlanner";
  EXPECT_THROW(runEpisode(scene, o), std::invalid_argument);
  o.planner = "POSH";
  o.parameters = {{"no_such_parameter", "1"}};
  EXPECT_THROW(runEpisode(scene, o), std::invalid_argument);
  o.parameters = {};
  o.budget = 0;
  EXPECT_THROW(runEpisode(scene, o), std::invalid_argument);
}
