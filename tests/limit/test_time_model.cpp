// The time model (docs/design.md §4.1): the space-time search ending soon after the earliest
// arrival, trajectories kept near a guide, the seeder's per-chain seeds in distinct homotopy
// classes, and what the planners make of them: POSH's plan at t = 0 collision-free wherever
// the limit says a trajectory exists (oracle prediction), and an episode that arrives about as
// early as the limit instead of at the horizon.

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "posh/bench/Limit.h"
#include "posh/graph/CostToGo.h"
#include "posh/graph/SpaceTimeSearch.h"
#include "posh/graph/SpaceTimeSeeder.h"
#include "posh/homotopy/HSignature.h"
#include "posh/online/Episode.h"
#include "posh/planners/GraphPlanner.h"
#include "posh/planners/PlannerRegistry.h"
#include "posh/scene/DynamicScene.h"
#include "posh/scene/SceneDistance.h"
#include "posh/scene/SceneFamilies.h"
#include "posh/scene/SceneLoader.h"

#include "../planners/PlannerTestUtil.h"

namespace {

using Eigen::Vector3d;
using Eigen::VectorXd;
using posh::graph::SpaceTimeOptions;
using posh::graph::SpaceTimeProblem;
using posh::graph::SpaceTimeSearch;

// A 20 x 10 m hall from (2, 5) to (18, 5), robot radius 0.5 m at 1 m/s, dt 0.5 s, with the
// obstacles given (YAML list entries).
std::shared_ptr<const posh::scene::Scene> hall(const std::string& obstacles, double duration) {
  const std::string yaml =
      "name: hall\n"
      "workspace: {dimension: 2, lower: [0, 0], upper: [20, 10]}\n"
      "robot: {radius: 0.5, max_speed: 1.0}\n"
      "start: [2, 5]\n"
      "goal: [18, 5]\n"
      "horizon: {duration: " +
      std::to_string(duration) +
      ", dt: 0.5}\n"
      "noise: {execution: 0, localization: 0}\n"
      "seed: 1\n"
      "obstacles:\n" +
      obstacles;
  return std::make_shared<const posh::scene::Scene>(posh::scene::parseScene(yaml));
}

// A wall at x = 10 with a gap y in [4, 6].
const std::string kWall =
    "  - {name: wall_low, shape: box, size: [1, 4], center: [10, 2]}\n"
    "  - {name: wall_high, shape: box, size: [1, 4], center: [10, 8]}\n";
// A disc of radius 1.5 m in the middle of the hall.
const std::string kPillar = "  - {name: pillar, shape: circle, radius: 1.5, center: [10, 5]}\n";

SpaceTimeProblem hallProblem(const posh::scene::Scene& sc, double until) {
  SpaceTimeProblem p;
  p.dimension = 2;
  p.lower = sc.workspace.lower;
  p.upper = sc.workspace.upper;
  p.start = sc.start;
  p.goal = sc.goal;
  p.goal_tolerance = 0.5;
  p.robot_radius = sc.robot.radius;
  p.max_speed = sc.robot.max_speed;
  for (double t = 0; t <= until + 1e-9; t += 0.5) p.times.push_back(t);
  return p;
}

SpaceTimeOptions grid() {
  SpaceTimeOptions o;
  o.layer_stride = 1;
  o.resolution = 0.1;
  return o;
}

TEST(TimeModel, SearchEndsAfterTheEarliestArrivalTimesTheFactor) {
  const auto sc = hall(kWall, 40);
  const posh::scene::DynamicScene dyn(sc, 0);
  const posh::scene::SceneDistance truth(dyn);
  const SpaceTimeProblem p = hallProblem(*sc, 40);
  SpaceTimeSearch full(truth, grid());
  const auto whole = full.solve(p);
  ASSERT_TRUE(whole.feasible);
  EXPECT_EQ(whole.layer_times.size(), p.times.size());
  // Straight through the gap at full speed: 15.5 m to the goal ball, 15.5 s (layer 31).
  EXPECT_DOUBLE_EQ(whole.arrival_time, 15.5);
  SpaceTimeOptions o = grid();
  o.end_after_arrival = 1.5;
  SpaceTimeSearch early(truth, o);
  const auto cut = early.solve(p);
  ASSERT_TRUE(cut.feasible);
  EXPECT_DOUBLE_EQ(cut.arrival_time, 15.5);
  // ceil(1.5 * 31) = 47 layers after the start.
  ASSERT_EQ(cut.layer_times.size(), 48u);
  EXPECT_DOUBLE_EQ(cut.layer_times.back(), 23.5);
  // A floor on the end.
  o.end_after_arrival = 1.0;
  o.end_min_layers = 60;
  SpaceTimeSearch floor(truth, o);
  EXPECT_EQ(floor.solve(p).layer_times.size(), 61u);
}

TEST(TimeModel, GuidedPathFollowsTheGuideWhereItCanAndIsFeasible) {
  const auto sc = hall(kPillar, 30);
  const posh::scene::DynamicScene dyn(sc, 0);
  const posh::scene::SceneDistance truth(dyn);
  const SpaceTimeProblem p = hallProblem(*sc, 30);
  SpaceTimeSearch search(truth, grid());
  EXPECT_THROW(search.guidedPath({}), std::logic_error);
  ASSERT_TRUE(search.solve(p).feasible);
  const std::size_t layers = p.times.size();
  EXPECT_THROW(search.guidedPath(std::vector<Vector3d>(layers - 1)), std::invalid_argument);
  // Guides along y = 8 and y = 2 (above and below the pillar), and one through it.
  for (const double y : {8.0, 2.0, 5.0}) {
    std::vector<Vector3d> guide(layers);
    for (std::size_t k = 0; k < layers; ++k) {
      const double s = static_cast<double>(k) / (layers - 1);
      guide[k] = Vector3d(2 + 16 * s, k == 0 || k + 1 == layers ? 5.0 : y, 0);
    }
    const auto path = search.guidedPath(guide);
    ASSERT_EQ(path.size(), layers);
    EXPECT_EQ(path.front(), p.start);
    EXPECT_LE((path.back() - p.goal).norm(), p.goal_tolerance + 1e-9);
    double y_at_pillar = 0;
    for (std::size_t k = 0; k < layers; ++k) {
      EXPECT_GE(truth.minDistance(path[k], p.times[k]), p.robot_radius - 1e-9) << "layer " << k;
      if (k > 0) {
        EXPECT_LE((path[k] - path[k - 1]).norm(), 0.5 * 1.0 + 1e-6);
      }
      if (std::fabs(path[k].x() - 10) < 0.1) y_at_pillar = path[k].y();
    }
    // It passes the pillar on the guide's side (the middle guide on one of them).
    if (y > 5) {
      EXPECT_GT(y_at_pillar, 7.0);
    } else if (y < 5) {
      EXPECT_LT(y_at_pillar, 3.0);
    } else {
      EXPECT_GT(std::fabs(y_at_pillar - 5), 2.0);
    }
  }
}

// The pillar hall's seeder against the true obstacles (times are set per request) and the
// graph settings it reads: 3 chains, dt 0.5 s.
struct PillarSeeder {
  static SpaceTimeProblem worldOf(const posh::scene::Scene& sc) {
    SpaceTimeProblem world = hallProblem(sc, 0);
    world.times.clear();
    return world;
  }
  std::shared_ptr<const posh::scene::Scene> sc = hall(kPillar, 30);
  posh::scene::DynamicScene dyn{sc, 0};
  posh::scene::SceneDistance truth{dyn};
  posh::graph::SpaceTimeSeeder seeder{truth, worldOf(*sc)};
  posh::graph::TrajectoryGraphSettings s = [] {
    posh::graph::TrajectoryGraphSettings t;
    t.chains = 3;
    t.dt = 0.5;
    t.max_obstacles = 1;
    return t;
  }();
};

TEST(TimeModel, SeederGivesOneSeedPerClassAndSizesTheGraph) {
  PillarSeeder f;
  const auto& sc = f.sc;
  auto& seeder = f.seeder;
  auto& s = f.s;
  s.ellipse_ratio = 0.6;
  posh::graph::SeedRequest request;
  request.start = sc->start.head(2);
  request.goal = sc->goal.head(2);
  request.max_layers = 60;
  request.slack = 1.25;
  const auto plan = seeder.plan(s, request);
  ASSERT_TRUE(plan.feasible);
  // Around the pillar, kept at the robot radius plus the safety distance (1.5 + 0.5 + 0.5 m):
  // two 7.60 m tangents and a 1.59 m arc, less the goal ball's 0.25 m, at the seeds' 0.9 m/s
  // (kSpeedHingeFraction): 18.4 s, and a grid whose directions keep about 90 % of the speed at
  // worst.
  EXPECT_GT(plan.earliest_arrival, 18.4);
  EXPECT_LT(plan.earliest_arrival, 21.5);
  const int earliest_layer = static_cast<int>(std::lround(plan.earliest_arrival / 0.5));
  EXPECT_EQ(plan.layers, static_cast<int>(std::ceil(1.25 * earliest_layer)));
  ASSERT_EQ(plan.seeds.size(), 3u);
  // The outer chains' guides pass on either side; the middle one's, straight through the
  // pillar, is bent to a side one of them already holds, so it keeps its ellipse.
  std::vector<posh::homotopy::Word> words;
  for (const auto& seed : plan.seeds) {
    if (seed.empty()) continue;
    ASSERT_EQ(static_cast<int>(seed.size()), plan.layers + 1);
    std::vector<Eigen::Vector2d> planar;
    for (const auto& q : seed) planar.push_back(q.head<2>());
    words.push_back(posh::homotopy::signature(planar, {Eigen::Vector2d(10, 5)}));
  }
  ASSERT_EQ(words.size(), 2u);
  EXPECT_NE(words[0], words[1]);
  EXPECT_TRUE(plan.seeds[1].empty());
  // Fixed arrival: the graph keeps max_layers, and the seeds span them.
  request.slack = 0;
  const auto fixed = seeder.plan(s, request);
  ASSERT_TRUE(fixed.feasible);
  EXPECT_EQ(fixed.layers, 60);
  EXPECT_EQ(fixed.seeds.front().size(), 61u);
}

TEST(TimeModel, SeederFollowsAGuideThroughAnObstacleOnACollisionFreeWay) {
  // The rescue's request (ClassKeeper::rescue): a fixed number of layers and a guide, here the
  // straight line through the pillar; the seed is the search's way nearest it.
  PillarSeeder f;
  const auto& sc = f.sc;
  auto& seeder = f.seeder;
  const auto& s = f.s;
  const int layers = 40;
  std::vector<std::vector<VectorXd>> guides(1);
  std::vector<VectorXd>& guide = guides[0];
  for (int k = 0; k <= layers; ++k) {
    guide.push_back(sc->start.head(2) +
                    (static_cast<double>(k) / layers) * (sc->goal.head(2) - sc->start.head(2)));
  }
  posh::graph::SeedRequest request;
  request.start = sc->start.head(2);
  request.goal = sc->goal.head(2);
  request.max_layers = layers;
  request.guides = &guides;
  const auto plan = seeder.plan(s, request);
  ASSERT_TRUE(plan.feasible);
  EXPECT_EQ(plan.layers, layers);
  ASSERT_EQ(plan.seeds.size(), 1u);
  const auto& seed = plan.seeds[0];
  ASSERT_EQ(seed.size(), guide.size());
  EXPECT_EQ(seed.front(), guide.front());
  EXPECT_EQ(seed.back(), guide.back());
  double detour = 0.0;
  for (std::size_t k = 0; k < seed.size(); ++k) {
    // Clear of the pillar by the robot radius (the search asks for the safety distance too
    // where it can), the pillar's centre measured directly.
    EXPECT_GE((seed[k] - Eigen::Vector2d(10, 5)).norm(), 1.5 + 0.5) << "layer " << k;
    detour = std::max(detour, (seed[k] - guide[k]).norm());
    // Within the graph's speed limit (1 m/s, 0.5 s), the last step into the goal too.
    if (k > 0) {
      EXPECT_LE((seed[k] - seed[k - 1]).norm(), 1.0 * 0.5 + 1e-9) << "layer " << k;
    }
  }
  // Near the guide: around the pillar, not around the hall.
  EXPECT_GT(detour, 2.0);
  EXPECT_LT(detour, 4.5);
  // A guide that does not match the layers is refused.
  guide.pop_back();
  EXPECT_THROW(seeder.plan(s, request), std::invalid_argument);
}

// The plan's smallest clearance against the true obstacles at its own times, every state of
// the returned dense path and the midpoint of each pair (the planner's path is 5 states per
// edge).
double plannedClearance(const posh::planners::GraphPlanner& planner,
                        const posh::scene::DynamicScene& dyn) {
  const posh::scene::SceneDistance truth(dyn);
  const auto& states = planner.lastPathStates();
  const auto& times = planner.lastPathTimes();
  const int d = dyn.scene().dimension();
  double worst = 1e300;
  for (std::size_t i = 0; i < states.size(); ++i) {
    Vector3d p = Vector3d::Zero();
    p.head(d) = states[i].head(d);
    worst = std::min(worst, truth.minDistance(p, dyn.time() + times[i]) - dyn.scene().robot.radius);
    if (i + 1 < states.size()) {
      Vector3d q = Vector3d::Zero();
      q.head(d) = states[i + 1].head(d);
      const double t = dyn.time() + 0.5 * (times[i] + times[i + 1]);
      worst = std::min(worst, truth.minDistance(0.5 * (p + q), t) - dyn.scene().robot.radius);
    }
  }
  return worst;
}

TEST(TimeModel, SearchRescueGivesAFeasibleBestPathWhereTheGraphHadNone) {
  // One chain on the straight line through the pillar's centre, which the optimisation cannot
  // leave (the obstacle's pull is symmetric about it): the graph's best path collides. With
  // search_regrowth the search's way nearest it becomes a chain and the best path.
  const auto sc = hall(kPillar, 30);
  for (const bool rescue : {false, true}) {
    SCOPED_TRACE(rescue ? "search_regrowth=1" : "search_regrowth=0");
    auto dyn = std::make_shared<posh::scene::DynamicScene>(sc, 0);
    const auto si = posh::ompl_bridge::makeSpaceInformation(dyn);
    auto planner = posh::planners::allocatePlanner("POSH", si);
    auto* graph = dynamic_cast<posh::planners::GraphPlanner*>(planner.get());
    ASSERT_NE(graph, nullptr);
    for (const auto& [key, value] : std::vector<std::pair<std::string, std::string>>{
             {"prediction", "none"},
             {"chains", "1"},
             {"space_time_seeds", "0"},
             {"arrival", "fixed"},
             {"search_regrowth", rescue ? "1" : "0"}}) {
      ASSERT_EQ(graph->setParameter(key, value), "") << key;
    }
    planner->setProblemDefinition(posh::testing::makeProblem(si, *sc));
    planner->setup();
    const auto status = planner->solve(5.0);
    const auto* g = graph->trajectoryGraph();
    ASSERT_NE(g, nullptr);
    EXPECT_EQ(graph->classStats().rescued, rescue);
    EXPECT_EQ(g->best().feasible, rescue);
    EXPECT_EQ(graph->lastCheck().collision_free, rescue);
    EXPECT_EQ(status == ompl::base::PlannerStatus::EXACT_SOLUTION, rescue);
    if (rescue) {
      EXPECT_GE(plannedClearance(*graph, *dyn), 0.0);
    }
  }
}

TEST(TimeModel, OraclePlanAtStartIsCollisionFreeWhereTheLimitIsFeasible) {
  // Generated scenes at seeds no table uses, and committed ones.
  std::vector<std::shared_ptr<const posh::scene::Scene>> scenes;
  for (const char* family : {"forest", "passage", "crossing"}) {
    for (std::uint64_t seed = 2000; seed < 2004; ++seed) {
      scenes.push_back(std::make_shared<const posh::scene::Scene>(
          posh::scene::generateFamilyScene(family, seed)));
    }
  }
  scenes.push_back(posh::testing::loadCommittedScene("narrow_passage"));
  scenes.push_back(posh::testing::loadCommittedScene("forest_01"));
  int feasible = 0;
  for (const auto& sc : scenes) {
    const auto limit = posh::bench::computeLimit(sc, 0, 1, 0);
    if (!limit.feasible) continue;
    ++feasible;
    auto dyn = std::make_shared<posh::scene::DynamicScene>(sc, 0);
    const auto si = posh::ompl_bridge::makeSpaceInformation(dyn);
    auto planner = posh::planners::allocatePlanner("POSH", si);
    auto* graph = dynamic_cast<posh::planners::GraphPlanner*>(planner.get());
    ASSERT_NE(graph, nullptr);
    ASSERT_EQ(graph->setParameter("prediction", "oracle"), "");
    planner->setProblemDefinition(posh::testing::makeProblem(si, *sc));
    planner->setup();
    planner->solve(5.0);
    // Collision-free at its own times, by the motion validator's timed check and by sampling
    // the true distances here (to the goal, or to the window's end on the longer scenes). (The
    // graph's own feasibility also asks every edge to be within the speed limit; a rest-to-rest GP
    // profile to an early arrival can exceed it in the middle, which the step rule clips:
    // docs/design.md §4.1.)
    EXPECT_TRUE(graph->lastCheck().collision_free)
        << sc->name << ": " << graph->lastCheck().reason << " at " << graph->lastCheck().failed_at;
    EXPECT_GE(plannedClearance(*graph, *dyn), 0.0) << sc->name;
  }
  EXPECT_GE(feasible, 10);
}

TEST(TimeModel, EpisodesCountTheirSearchRescues) {
  // The pillar episode of the test above: at least the first step's plan is a rescue, and the
  // metric counts the recorded steps.
  posh::online::EpisodeOptions o;
  o.planner = "POSH";
  o.budget = 1.0;
  o.parameters = {
      {"prediction", "none"}, {"chains", "1"}, {"space_time_seeds", "0"}, {"arrival", "fixed"}};
  const auto episode = posh::online::runEpisode(hall(kPillar, 30), o);
  ASSERT_FALSE(episode.steps.empty());
  EXPECT_TRUE(episode.steps.front().rescued);
  int recorded = 0;
  for (const auto& st : episode.steps) recorded += st.rescued ? 1 : 0;
  EXPECT_EQ(recorded, episode.metrics.rescue_steps);
  EXPECT_FALSE(episode.metrics.collided);
  EXPECT_TRUE(episode.metrics.reached_goal);
}

TEST(TimeModel, EarliestArrivalReachesTheGoalAboutAsEarlyAsTheLimit) {
  const auto sc = hall(kPillar, 40);
  const auto limit = posh::bench::computeLimit(sc, 0, 10, 0);
  ASSERT_TRUE(limit.feasible);
  posh::online::EpisodeOptions o;
  o.planner = "POSH";
  o.budget = 1.0;
  // Rebuilt windows: the arrival the search decides, within issue 22's 1.3 times the limit.
  o.parameters = {{"arrival", "earliest"}, {"window_growth", "0"}};
  const auto early = posh::online::runEpisode(sc, o);
  EXPECT_TRUE(early.metrics.success);
  EXPECT_GT(early.metrics.time_to_goal, 0.0);
  EXPECT_LE(early.metrics.time_to_goal, 1.3 * limit.time_to_goal);
  // A growing window (the default) paces the robot by its far end: 1.36 times here, where the
  // robot starts below the pillar and the far end, on the static world's shortest path, goes
  // above it (the two sides tie), so it switches once (docs/design.md §4.2).
  o.parameters = {{"arrival", "earliest"}};
  const auto grown = posh::online::runEpisode(sc, o);
  EXPECT_TRUE(grown.metrics.success);
  EXPECT_LE(grown.metrics.time_to_goal, 1.4 * limit.time_to_goal);
  // The paper's fixed arrival takes the whole horizon.
  o.parameters = {{"arrival", "fixed"}};
  const auto fixed = posh::online::runEpisode(sc, o);
  EXPECT_TRUE(fixed.metrics.success);
  EXPECT_GE(fixed.metrics.time_to_goal, 0.9 * 40);
}

}  // namespace

namespace {

TEST(TimeModel, CostToGoIsThePathLengthAroundStaticObstacles) {
  // The hall with its wall at x = 10 and a gap y in [4, 6].
  const auto sc = hall(kWall, 30);
  const posh::scene::DynamicScene dyn(sc, 0);
  const posh::scene::SceneDistance truth(dyn);
  posh::graph::CostToGoProblem p;
  p.lower = sc->workspace.lower;
  p.upper = sc->workspace.upper;
  p.goal = sc->goal;
  p.robot_radius = 0.5;
  p.cell = 0.1;
  const posh::graph::CostToGo field(truth, p);
  // On the goal's side of the wall, free space: the straight distance, and 8-connected steps
  // are at most 8.3 % longer (the octile metric), plus a cell.
  const Vector3d near(14, 2, 0);
  const double straight = (near - sc->goal).norm();
  EXPECT_GE(field.cost(near), straight - 0.1);
  EXPECT_LE(field.cost(near), 1.083 * straight + 0.1);
  // From behind the wall at y = 1 the way leads through the gap, whose free part (radius 0.5)
  // is y in [4.5, 5.5]: at least the distance to the gap's corner and on to the goal.
  const Vector3d behind(6, 1, 0);
  const Vector3d corner(9, 4.5, 0), corner2(11, 4.5, 0);
  const double via = (behind - corner).norm() + 2.0 + (corner2 - sc->goal).norm();
  EXPECT_GE(field.cost(behind), via - 0.2);
  EXPECT_LE(field.cost(behind), 1.083 * via + 0.2);
  // Walking down the field from there passes the gap, never through the wall.
  for (double d = 0.5; d < field.cost(behind); d += 0.5) {
    const Vector3d q = field.along(behind, d);
    EXPECT_GE(truth.minDistance(q, 0.0), 0.5 - 0.1) << "at " << d << " m";
  }
  EXPECT_LE((field.along(behind, 1e9) - sc->goal).norm(), 1e-9);
  // A goal outside the box is refused.
  p.goal = Vector3d(30, 5, 0);
  EXPECT_THROW(posh::graph::CostToGo(truth, p), std::invalid_argument);
}

TEST(TimeModel, RecedingHorizonKeepsTheGraphToTheWindow) {
  // Both ways of keeping the window ahead: growing one layer per step (window_growth, the
  // default) and rebuilding every half window.
  for (const bool growth : {true, false}) {
    SCOPED_TRACE(growth ? "window_growth=1" : "window_growth=0");
    const auto sc =
        std::make_shared<const posh::scene::Scene>(posh::scene::generateFamilyScene("route", 2001));
    auto dyn = std::make_shared<posh::scene::DynamicScene>(sc, 0);
    const auto si = posh::ompl_bridge::makeSpaceInformation(dyn);
    auto planner = posh::planners::allocatePlanner("POSH", si);
    auto* graph = dynamic_cast<posh::planners::GraphPlanner*>(planner.get());
    ASSERT_NE(graph, nullptr);
    ASSERT_EQ(graph->setParameter("window", "10"), "");
    ASSERT_EQ(graph->setParameter("window_growth", growth ? "1" : "0"), "");
    auto pdef = posh::testing::makeProblem(si, *sc);
    planner->setProblemDefinition(pdef);
    planner->setup();
    const int window_layers = static_cast<int>(std::ceil(10.0 / sc->horizon.dt));
    const int d = sc->dimension();
    std::vector<VectorXd> window_ends;  // one per far end the graph had
    int grown = 0;                      // steps whose graph was the last one, one layer longer
    int last_layers = -1;
    for (int step = 0; step < 3 * window_layers; ++step) {
      planner->solve(5.0);
      const auto* g = graph->trajectoryGraph();
      ASSERT_NE(g, nullptr);
      // The graph ahead of the robot spans at most the window.
      EXPECT_LE(g->settings().support_states - g->rootLayer(), window_layers) << "step " << step;
      if (g->settings().support_states == last_layers + 1) ++grown;
      last_layers = g->settings().support_states;
      // The graph ends at a window end short of the goal, until the goal is within a window.
      const VectorXd end = g->state(g->topology().goal()).head(d);
      EXPECT_GT((end - sc->goal.head(d)).norm(), 1.0) << "step " << step;
      if (window_ends.empty() || (window_ends.back() - end).norm() > 1e-6) {
        window_ends.push_back(end);
      }
      ASSERT_TRUE(graph->canCommitStep());
      dyn->advance(sc->horizon.dt);
      const VectorXd next = graph->plannedStateAt(sc->horizon.dt).head(d);
      graph->commitStep(next);
      posh::ompl_bridge::fromPosition(Vector3d(next.x(), next.y(), 0), d, pdef->getStartState(0));
    }
    if (growth) {
      // A new far end every step, one layer further each time but for the rebuilds (every two
      // windows of steps).
      EXPECT_GE(window_ends.size(), static_cast<std::size_t>(3 * window_layers - 2));
      EXPECT_GE(grown, 3 * window_layers - 4);
    } else {
      // Rebuilt ahead about every half window.
      EXPECT_GE(window_ends.size(), 4u);
      EXPECT_EQ(grown, 0);
    }
    // And the whole episode arrives.
    posh::online::EpisodeOptions o;
    o.planner = "POSH";
    o.budget = 1.0;
    o.parameters = {{"window", "10"}, {"window_growth", growth ? "1" : "0"}};
    const auto episode = posh::online::runEpisode(sc, o);
    EXPECT_TRUE(episode.metrics.reached_goal);
  }
}

}  // namespace
