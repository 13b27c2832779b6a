// The parts of an online step (posh/online/EpisodeSteps.h), each alone: the sample check, the
// executed motion, the metrics tally, the graph planner's planned state and the planner call.
#include <gtest/gtest.h>

#include <cmath>

#include <ompl/util/Console.h>

#include "posh/ompl_bridge/OmplScene.h"
#include "posh/online/EpisodeSteps.h"
#include "posh/planners/GraphPlanner.h"
#include "posh/planners/PlannerRegistry.h"
#include "posh/scene/SceneLoader.h"

namespace {

namespace ob = ompl::base;
namespace steps = posh::online::steps;
using Eigen::Vector3d;

std::shared_ptr<const posh::scene::Scene> narrowPassage() {
  return std::make_shared<const posh::scene::Scene>(
      posh::scene::loadScene(std::string(POSH_SOURCE_DIR) + "/scenes/narrow_passage.yaml"));
}

struct World {
  std::shared_ptr<const posh::scene::Scene> scene = narrowPassage();
  std::shared_ptr<posh::scene::DynamicScene> dyn =
      std::make_shared<posh::scene::DynamicScene>(scene, 0);
  posh::scene::SceneDistance truth{*dyn};
};

TEST(EpisodeSteps, SampleCheckClearanceAndWorkspace) {
  World w;
  const auto& sc = *w.scene;
  // The start is free: clearance = distance - radius, no hit.
  const auto free = steps::checkSample(w.truth, sc, sc.start, 0.0, 0.0);
  EXPECT_FALSE(free.hit);
  EXPECT_NEAR(free.clearance, w.truth.minDistance(sc.start, 0.0) - sc.robot.radius, 1e-12);
  EXPECT_GE(free.clearance, 0.0);
  // Outside the workspace: a hit with clearance -1, however far the obstacles are.
  Vector3d outside = sc.workspace.upper;
  outside.x() += 100.0;
  const auto out = steps::checkSample(w.truth, sc, outside, 0.0, 0.0);
  EXPECT_TRUE(out.hit);
  EXPECT_EQ(out.clearance, -1.0);
  // On an obstacle's centre (narrow_passage's first obstacle starts inside the workspace): a hit
  // with negative clearance.
  const Vector3d centre = w.dyn->position(0, 0.0);
  ASSERT_TRUE(sc.workspace.contains(centre)) << centre.transpose();
  const auto in = steps::checkSample(w.truth, sc, centre, 0.0, 0.0);
  EXPECT_TRUE(in.hit);
  EXPECT_LT(in.clearance, 0.0);
  EXPECT_FALSE(in.unseen);  // it was there when the step was planned
  EXPECT_FALSE(out.unseen);
}

// A person who enters (a track's first sample) on the robot during a step: a hit that no
// planner of the present could have seen; one step later the same person was there to see.
const char* kEntering = R"(name: entering
workspace: {dimension: 2, lower: [0, 0], upper: [20, 10]}
robot: {radius: 0.3, max_speed: 1.5}
start: [2, 5]
goal: [18, 5]
horizon: {duration: 10, dt: 0.5}
obstacles:
  - {name: person, shape: circle, radius: 1.5, center: [2, 5],
     motion: {type: track, times: [0.7, 10], points: [[2, 5], [2, 5]]}}
)";

TEST(EpisodeSteps, AHitByAnObstacleThatAppearedDuringTheStepIsUnseen) {
  const auto sc = std::make_shared<const posh::scene::Scene>(
      posh::scene::parseScene(kEntering, "entering.yaml"));
  const auto dyn = std::make_shared<posh::scene::DynamicScene>(sc, 0);
  const posh::scene::SceneDistance truth(*dyn);
  const Vector3d at(2.5, 5, 0);
  EXPECT_FALSE(steps::checkSample(truth, *sc, at, 0.6, 0.5).hit);  // not there yet
  const auto entered = steps::checkSample(truth, *sc, at, 0.8, 0.5);
  EXPECT_TRUE(entered.hit);
  EXPECT_TRUE(entered.unseen);
  const auto seen = steps::checkSample(truth, *sc, at, 1.2, 1.0);
  EXPECT_TRUE(seen.hit);
  EXPECT_FALSE(seen.unseen);
  // A whole episode: the robot cannot be 1.8 m away 0.7 s after starting from rest at 1.5 m/s.
  posh::online::EpisodeOptions o;
  o.planner = "GPMP2";
  o.budget = 0.2;
  const auto result = posh::online::runEpisode(sc, o);
  EXPECT_TRUE(result.metrics.collided);
  EXPECT_TRUE(result.metrics.collided_unseen);
}

TEST(EpisodeSteps, TallyCountsEverySampleOnce) {
  posh::online::EpisodeResult result;
  steps::SampleTally tally;
  tally.add(Vector3d(0, 0, 0), 0.0, {1.0, false}, result);
  tally.add(Vector3d(3, 4, 0), 0.1, {-0.2, true}, result);
  tally.add(Vector3d(3, 4, 0), 0.2, {-1.0, true}, result);
  tally.add(Vector3d(6, 8, 0), 0.3, {0.5, false}, result);
  posh::online::EpisodeMetrics m;
  tally.finish(m);
  EXPECT_EQ(tally.samples(), 4);
  EXPECT_TRUE(m.collided);
  EXPECT_DOUBLE_EQ(m.collision_intensity, 50.0);
  EXPECT_DOUBLE_EQ(m.min_clearance, -1.0);
  EXPECT_DOUBLE_EQ(m.distance, 10.0);
  ASSERT_EQ(result.executed.size(), 4u);
  EXPECT_EQ(result.executed_in_collision, (std::vector<char>{0, 1, 1, 0}));
  EXPECT_EQ(result.executed_times[3], 0.3);
}

TEST(EpisodeSteps, TallyJudgesTheFirstHitOnly) {
  for (const bool first_unseen : {false, true}) {
    posh::online::EpisodeResult result;
    steps::SampleTally tally;
    tally.add(Vector3d(0, 0, 0), 0.0, {1.0, false, false}, result);
    tally.add(Vector3d(1, 0, 0), 0.1, {-0.2, true, first_unseen}, result);
    tally.add(Vector3d(2, 0, 0), 0.2, {-0.2, true, !first_unseen}, result);
    posh::online::EpisodeMetrics m;
    tally.finish(m);
    EXPECT_TRUE(m.collided);
    EXPECT_EQ(m.collided_unseen, first_unseen);
  }
}

TEST(EpisodeSteps, FinishMetrics) {
  posh::online::EpisodeMetrics m;
  m.collided = false;
  steps::finishMetrics(m, Vector3d(0.3, 0, 0), Vector3d::Zero(), 0.5, {3.0, 1.0, 2.0});
  EXPECT_TRUE(m.reached_goal);
  EXPECT_TRUE(m.success);
  EXPECT_DOUBLE_EQ(m.final_goal_distance, 0.3);
  EXPECT_EQ(m.time_step_median_ms, 2.0);
  EXPECT_EQ(m.time_step_p95_ms, 3.0);
  EXPECT_EQ(m.step_times_ms.size(), 3u);
  m.collided = true;
  steps::finishMetrics(m, Vector3d(0.3, 0, 0), Vector3d::Zero(), 0.5, {});
  EXPECT_FALSE(m.success);
}

TEST(EpisodeSteps, MotionSamplesStartAtTheRobotAndEndAtTheExecutedEnd) {
  const Vector3d position(1, 1, 0), velocity(1, 0, 0), measured(1.1, 1, 0);
  const double dt = 0.5, max_speed = 2.0;
  // Hermite: from the true state to the executed end with the target velocity.
  steps::Motion h;
  h.kind = steps::Motion::Kind::Hermite;
  h.target = Vector3d(2, 1, 0);
  h.target_velocity = Vector3d(1, 0, 0);
  const Vector3d end(2.05, 1.0, 0);
  EXPECT_TRUE(steps::motionSample(h, position, velocity, measured, end, 0.0, dt, max_speed)
                  .isApprox(position));
  EXPECT_TRUE(
      steps::motionSample(h, position, velocity, measured, end, 1.0, dt, max_speed).isApprox(end));
  // Polyline: at max speed along the plan (which starts at the measured position), shifted to
  // where the robot is; the target is max_speed * dt along.
  const steps::Motion p =
      steps::polylineMotion({measured, Vector3d(11.1, 1, 0)}, position, measured, max_speed, dt);
  EXPECT_TRUE(p.target.isApprox(Vector3d(2, 1, 0)));
  EXPECT_TRUE(p.target_velocity.isApprox(Vector3d(2, 0, 0)));
  EXPECT_TRUE(steps::motionSample(p, position, velocity, measured, p.target, 0.5, dt, max_speed)
                  .isApprox(Vector3d(1.5, 1, 0)));
  // No plan: stay.
  const steps::Motion none = steps::polylineMotion({}, position, measured, max_speed, dt);
  EXPECT_TRUE(none.target.isApprox(position));
  EXPECT_TRUE(steps::motionSample(none, position, velocity, measured, position, 0.7, dt, max_speed)
                  .isApprox(position));
}

TEST(EpisodeSteps, PlanStepAndGraphMotionFollowPlannedStateAt) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  World w;
  const auto& sc = *w.scene;
  const int d = sc.dimension();
  const double dt = sc.horizon.dt;
  const ob::SpaceInformationPtr si = posh::ompl_bridge::makeSpaceInformation(w.dyn);
  auto planner = posh::planners::allocatePlanner("GPMP2", si);
  auto& graph = dynamic_cast<posh::planners::GraphPlanner&>(*planner);
  EXPECT_THROW(graph.plannedStateAt(dt), std::logic_error);
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<> start(si), goal(si);
  posh::ompl_bridge::fromPosition(sc.start, d, start.get());
  posh::ompl_bridge::fromPosition(sc.goal, d, goal.get());
  pdef->setStartAndGoalStates(start, goal, 0.05);
  planner->setProblemDefinition(pdef);
  planner->setup();
  // Stay-put motion without a plan.
  const steps::Motion idle = steps::graphMotion(graph, d, dt, sc.start, sc.robot.max_speed);
  EXPECT_TRUE(idle.target.isApprox(sc.start));
  EXPECT_TRUE(idle.plan.empty());

  const steps::PlanOutcome out = steps::planStep(*planner, *pdef, sc.start, d, 1.0, true);
  EXPECT_GT(out.compute_ms, 0.0);
  ASSERT_FALSE(graph.lastPathStates().empty());
  // plannedStateAt(dt) is the next support state: time dt after the root.
  const Eigen::VectorXd at_dt = graph.plannedStateAt(dt);
  const auto& times = graph.lastPathTimes();
  const auto k = static_cast<std::size_t>(
      std::find_if(times.begin(), times.end(), [&](double t) { return t >= dt - 1e-9; }) -
      times.begin());
  ASSERT_LT(k, times.size());
  EXPECT_NEAR(times[k], dt, 1e-9);
  EXPECT_TRUE(at_dt.isApprox(graph.lastPathStates()[k]));
  EXPECT_TRUE(graph.plannedStateAt(0.0).isApprox(graph.lastPathStates().front()));
  EXPECT_TRUE(graph.plannedStateAt(1e9).isApprox(graph.lastPathStates().back()));
  // The commanded motion goes there, with that velocity.
  const steps::Motion m = steps::graphMotion(graph, d, dt, sc.start, sc.robot.max_speed);
  EXPECT_EQ(m.kind, steps::Motion::Kind::Hermite);
  EXPECT_TRUE(m.target.head(d).isApprox(at_dt.head(d)));
  EXPECT_TRUE(m.target_velocity.head(d).isApprox(at_dt.segment(d, d)));
  EXPECT_EQ(m.plan.size(), graph.lastPathStates().size());
  // A slow robot: the same direction, pulled in to max_speed * dt, velocity capped.
  const double slow = 0.5 * (at_dt.head(d) - sc.start.head(d)).norm() / dt;  // [m/s]
  ASSERT_GT(slow, 0.0);
  const steps::Motion capped = steps::graphMotion(graph, d, dt, sc.start, slow);
  EXPECT_NEAR((capped.target - sc.start).norm(), slow * dt, 1e-12);
  EXPECT_NEAR((capped.target - sc.start).normalized().dot((m.target - sc.start).normalized()), 1.0,
              1e-12);
  EXPECT_LE(capped.target_velocity.norm(), slow + 1e-12);
  // The planner was given the measured state as its start.
  ASSERT_EQ(pdef->getStartStateCount(), 1u);
  EXPECT_TRUE(posh::ompl_bridge::toPosition(pdef->getStartState(0), d).isApprox(sc.start));
}

}  // namespace
