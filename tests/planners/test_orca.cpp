// ORCA, the reactive baseline: real scenes and the online loop, judged by distances it does not
// compute itself (the episode's own truth check, analytic disc distances), and bad input.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <memory>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>

#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/goals/GoalStates.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/util/Console.h>

#include "PlannerTestUtil.h"
#include "posh/online/Episode.h"
#include "posh/planners/ORCA.h"
#include "posh/planners/PlannerRegistry.h"

namespace ob = ompl::base;
using posh::scene::DynamicScene;
using posh::scene::Scene;
using posh::scene::Vec3;

namespace {

Scene corridorScene() {
  Scene s = posh::testing::emptySquareScene("orca_head_on", Vec3(2, 10, 0), Vec3(18, 10, 0), 20.0);
  s.robot.radius = 0.3;
  s.robot.max_speed = 1.5;
  return s;
}

// A person (radius 0.3) walking straight at the robot along its line, 1.2 m/s, from x = 17.
std::shared_ptr<const Scene> headOnScene() {
  Scene s = corridorScene();
  posh::scene::Obstacle o;
  o.name = "walker";
  o.shape.kind = posh::scene::ShapeKind::Circle;
  o.shape.radius = 0.3;
  o.center = Vec3(17, 10, 0);
  o.motion.kind = posh::scene::MotionKind::Track;
  for (int k = 0; k <= 40; ++k) {
    o.motion.times.push_back(0.5 * k);
    o.motion.points.push_back(Vec3(17 - 0.6 * k, 10, 0));
  }
  s.obstacles.push_back(o);
  posh::scene::validateScene(s);
  return std::make_shared<const Scene>(s);
}

// A wall across the way (static box 1 x 12 m at x = 10): a reactive planner stops before it.
std::shared_ptr<const Scene> wallScene() {
  Scene s = corridorScene();
  posh::scene::Obstacle o;
  o.name = "wall";
  o.shape.kind = posh::scene::ShapeKind::Box2D;
  o.shape.size = Vec3(1, 12, 0);
  o.center = Vec3(10, 10, 0);
  s.obstacles.push_back(o);
  posh::scene::validateScene(s);
  return std::make_shared<const Scene>(s);
}

// The walker's centre at time t: linear between its track samples (every 0.5 s).
Vec3 walkerAt(double t) {
  return Vec3(17 - 1.2 * t, 10, 0);
}

}  // namespace

TEST(ORCA, IsRegisteredByName) {
  const auto names = posh::planners::plannerNames();
  EXPECT_NE(std::find(names.begin(), names.end(), "ORCA"), names.end());
}

// The online loop with ORCA: the walker, who does not react, is passed without contact and the
// robot ends at the goal. Contact is judged by the analytic distance of the two discs along the
// executed motion, the straight walk (what ORCA prefers) would meet the walker head on.
TEST(ORCA, PassesAWalkerComingHeadOnAndReachesTheGoal) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  const auto sc = headOnScene();
  posh::online::EpisodeOptions options;
  options.planner = "ORCA";
  const posh::online::EpisodeResult r = posh::online::runEpisode(sc, options);
  EXPECT_TRUE(r.metrics.success);
  EXPECT_FALSE(r.metrics.collided);
  ASSERT_EQ(r.executed.size(), r.executed_times.size());
  double closest = 1e9, straight_closest = 1e9;
  for (std::size_t i = 0; i < r.executed.size(); ++i) {
    const double t = r.executed_times[i];
    closest = std::min(closest, (r.executed[i] - walkerAt(t)).head<2>().norm());
    const Vec3 straight(std::min(18.0, 2 + 1.5 * t), 10, 0);
    straight_closest = std::min(straight_closest, (straight - walkerAt(t)).head<2>().norm());
  }
  EXPECT_GE(closest, 0.6) << "robot and walker discs overlapped";
  EXPECT_LT(straight_closest, 0.1);  // the scene is a real test: the straight walk collides
}

// In front of a wall ORCA stops short of it (a reactive planner's local minimum), never in it:
// every executed point keeps its clearance, measured by the scene's distances.
TEST(ORCA, NeverEntersAStaticWall) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  const auto sc = wallScene();
  posh::online::EpisodeOptions options;
  options.planner = "ORCA";
  const posh::online::EpisodeResult r = posh::online::runEpisode(sc, options);
  EXPECT_FALSE(r.metrics.collided);
  EXPECT_GT(r.metrics.min_clearance, 0.0);
  EXPECT_FALSE(r.metrics.success);  // the goal is behind the wall
  // It got close: the wall's face is at x = 9.5, the robot's centre stops within a metre.
  double furthest = 0;
  for (const auto& p : r.executed) furthest = std::max(furthest, p.x());
  EXPECT_GT(furthest, 8.0);
  EXPECT_LT(furthest, 9.5 - 0.3);
}

TEST(ORCA, AnswersOneStepAndSaysWhatItCannotPlanOn) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  const auto sc = headOnScene();
  auto dyn = std::make_shared<DynamicScene>(sc);
  const auto si = posh::ompl_bridge::makeSpaceInformation(dyn);
  auto planner = std::make_shared<posh::planners::ORCA>(si);
  auto pdef = posh::testing::makeProblem(si, *sc);
  planner->setProblemDefinition(pdef);
  planner->setup();
  // The termination condition is honoured before any work.
  EXPECT_EQ(planner->solve(ob::PlannerTerminationCondition([] { return true; })),
            ob::PlannerStatus::TIMEOUT);
  // One step of dt at most max_speed, towards the goal while the walker is far.
  EXPECT_EQ(planner->solve(1.0), ob::PlannerStatus::APPROXIMATE_SOLUTION);
  auto path = std::dynamic_pointer_cast<ompl::geometric::PathGeometric>(pdef->getSolutionPath());
  ASSERT_NE(path, nullptr);
  ASSERT_EQ(path->getStateCount(), 2u);
  const Vec3 next = posh::ompl_bridge::toPosition(path->getState(1), 2);
  EXPECT_LE((next - sc->start).norm(), sc->robot.max_speed * sc->horizon.dt + 1e-9);
  EXPECT_GT(next.x(), sc->start.x() + 0.5);
  EXPECT_TRUE(planner->lastStepFeasible());

  // An app's own checker: no shapes or velocities to read.
  auto space = std::make_shared<ob::RealVectorStateSpace>(2);
  space->setBounds(0.0, 20.0);
  auto app_si = std::make_shared<ob::SpaceInformation>(space);
  app_si->setStateValidityChecker([](const ob::State*) { return true; });
  app_si->setup();
  auto app_planner = std::make_shared<posh::planners::ORCA>(app_si);
  auto app_pdef = std::make_shared<ob::ProblemDefinition>(app_si);
  ob::ScopedState<> a(app_si), b(app_si);
  a[0] = 1;
  a[1] = 1;
  b[0] = 5;
  b[1] = 5;
  app_pdef->setStartAndGoalStates(a, b);
  app_planner->setProblemDefinition(app_pdef);
  app_planner->setup();
  EXPECT_EQ(app_planner->solve(1.0), ob::PlannerStatus::ABORT);

  // A goal inside the static wall stays unreachable.
  const auto wall = wallScene();
  auto wall_dyn = std::make_shared<DynamicScene>(wall);
  const auto wall_si = posh::ompl_bridge::makeSpaceInformation(wall_dyn);
  Scene bad_goal = *wall;
  bad_goal.goal = Vec3(10, 10, 0);
  auto wall_planner = std::make_shared<posh::planners::ORCA>(wall_si);
  wall_planner->setProblemDefinition(posh::testing::makeProblem(wall_si, bad_goal));
  wall_planner->setup();
  EXPECT_EQ(wall_planner->solve(1.0), ob::PlannerStatus::INVALID_GOAL);
}

// A sampleable goal region is sampled once per goal object: OMPL's GoalStates hands out its
// states in turn, and a reactive planner that drew anew at every step would zig-zag between them.
TEST(ORCA, KeepsOneSampleOfAGoalRegion) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  const auto sc = headOnScene();
  auto dyn = std::make_shared<DynamicScene>(sc);
  const auto si = posh::ompl_bridge::makeSpaceInformation(dyn);
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<> start(si);
  posh::ompl_bridge::fromPosition(sc->start, 2, start.get());
  pdef->addStartState(start);
  auto goals = std::make_shared<ob::GoalStates>(si);
  for (const Vec3& g : {Vec3(18, 10, 0), Vec3(2, 18, 0)}) {
    ob::ScopedState<> s(si);
    posh::ompl_bridge::fromPosition(g, 2, s.get());
    goals->addState(s);
  }
  pdef->setGoal(goals);
  posh::planners::ORCA orca(si);
  orca.setProblemDefinition(pdef);
  orca.setup();
  ASSERT_EQ(orca.solve(1.0), ob::PlannerStatus::APPROXIMATE_SOLUTION);
  const Eigen::Vector2d first = orca.lastVelocity();
  ASSERT_EQ(orca.solve(1.0), ob::PlannerStatus::APPROXIMATE_SOLUTION);
  EXPECT_GT(first.dot(orca.lastVelocity()), 0.9 * first.squaredNorm());
}

TEST(ORCA, RejectsParametersOutsideTheirRanges) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  const auto sc = headOnScene();
  auto dyn = std::make_shared<DynamicScene>(sc);
  const auto planner =
      posh::planners::allocatePlanner("ORCA", posh::ompl_bridge::makeSpaceInformation(dyn));
  for (const auto& [key, value] :
       std::vector<std::pair<std::string, std::string>>{{"responsibility", "0"},
                                                        {"responsibility", "1.5"},
                                                        {"time_horizon", "-1"},
                                                        {"time_horizon", "nan"},
                                                        {"safety_distance", "11"},
                                                        {"neighbor_distance", "0"}}) {
    try {
      posh::planners::applyParameters(*planner, {{key, value}});
      ADD_FAILURE() << key << "=" << value << " accepted";
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("planner ORCA: " + key), std::string::npos) << what;
      EXPECT_TRUE(what.find("must be in") != std::string::npos ||
                  what.find("not a finite number") != std::string::npos)
          << what;
    }
  }
  posh::planners::applyParameters(*planner, {{"time_horizon", "4"}, {"responsibility", "0.5"}});
  const auto* orca = dynamic_cast<const posh::planners::ORCA*>(planner.get());
  ASSERT_NE(orca, nullptr);
  EXPECT_DOUBLE_EQ(orca->settings().time_horizon, 4.0);
  EXPECT_DOUBLE_EQ(orca->settings().responsibility, 0.5);
}

// The README names ORCA's defaults; they must be the planner's (as the graph planners' table is
// kept equal to their parameter table).
TEST(ORCA, TheReadmeStatesItsDefaults) {
  std::ifstream in(std::string(POSH_SOURCE_DIR) + "/README.md");
  ASSERT_TRUE(in) << "README.md not found";
  std::stringstream text;
  text << in.rdbuf();
  const std::string readme = text.str();
  const auto at = readme.find("`ORCA` declares its own:");
  ASSERT_NE(at, std::string::npos);
  const std::string paragraph = readme.substr(at, readme.find("\n\n", at) - at);
  const auto sc = headOnScene();
  auto dyn = std::make_shared<DynamicScene>(sc);
  posh::planners::ORCA orca(posh::ompl_bridge::makeSpaceInformation(dyn));
  const std::regex mention("`([a-z_]+)` \\(([0-9.]+)");
  int checked = 0;
  for (auto it = std::sregex_iterator(paragraph.begin(), paragraph.end(), mention);
       it != std::sregex_iterator(); ++it) {
    const std::string name = (*it)[1], value = (*it)[2];
    std::string actual;
    ASSERT_TRUE(orca.params().getParam(name, actual)) << name;
    EXPECT_DOUBLE_EQ(std::stod(actual), std::stod(value)) << "README.md: " << name;
    ++checked;
  }
  std::vector<std::string> names;
  orca.params().getParamNames(names);
  EXPECT_EQ(checked, static_cast<int>(names.size())) << "every parameter is stated";
}
