// The space-time limit (graph::SpaceTimeSearch through bench::computeLimit) on hand-made scenes
// with answers computed by hand, against a brute-force search, and its trajectories checked
// point by point against the scene's exact distances.

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "posh/bench/Limit.h"
#include "posh/graph/SpaceTimeSearch.h"
#include "posh/online/Episode.h"
#include "posh/scene/DynamicScene.h"
#include "posh/scene/SceneDistance.h"
#include "posh/scene/SceneLoader.h"

namespace {

using posh::bench::computeLimit;
using posh::bench::episodeCheckTimes;
using posh::graph::SpaceTimeOptions;

// A 20 x 10 m hall split by a wall at x = 10 (x in [9.5, 10.5]) with a gap y in [4, 6]. The
// robot (radius 0.5 m, 1 m/s) goes from (2, 5) to (18, 5). `door` is the obstacle that fills
// the gap, as a track present over `present`.
std::shared_ptr<const posh::scene::Scene> doorScene(double present_from, double present_until,
                                                    double duration) {
  const std::string yaml =
      "name: door\n"
      "workspace: {dimension: 2, lower: [0, 0], upper: [20, 10]}\n"
      "robot: {radius: 0.5, max_speed: 1.0}\n"
      "start: [2, 5]\n"
      "goal: [18, 5]\n"
      "horizon: {duration: " +
      std::to_string(duration) +
      ", dt: 0.5}\n"
      "noise: {execution: 0, localization: 0}\n"
      "seed: 1\n"
      "obstacles:\n"
      "  - {name: wall_low, shape: box, size: [1, 4], center: [10, 2]}\n"
      "  - {name: wall_high, shape: box, size: [1, 4], center: [10, 8]}\n"
      "  - name: door\n"
      "    shape: box\n"
      "    size: [1, 2]\n"
      "    center: [10, 5]\n"
      "    motion: {type: track, times: [" +
      std::to_string(present_from) + ", " + std::to_string(present_until) +
      "], points: [[10, 5], [10, 5]]}\n";
  return std::make_shared<const posh::scene::Scene>(posh::scene::parseScene(yaml));
}

// Fine enough for answers by hand: one check time per layer (no inflation between checks), the
// reach of one check (1 m/s x 0.05 s) one 0.05 m cell, the start and the answers on centres.
SpaceTimeOptions exactGrid() {
  SpaceTimeOptions o;
  o.layer_stride = 1;
  o.resolution = 0.05;
  o.path = true;
  return o;
}

constexpr int kSamples = 10;  // the benchmark's samples per step

TEST(Limit, CheckTimesAreTheEpisodesOwn) {
  // What runEpisode records as executed_times: the limit checks exactly there.
  auto sc = doorScene(100, 200, 5);
  posh::online::EpisodeOptions eo;
  eo.planner = "GPMP2";
  eo.samples_per_step = kSamples;
  eo.budget = 0.05;
  const auto episode = posh::online::runEpisode(sc, eo);
  const auto times = episodeCheckTimes(*sc, kSamples);
  ASSERT_EQ(times.size(), episode.executed_times.size());
  for (std::size_t k = 0; k < times.size(); ++k) EXPECT_EQ(times[k], episode.executed_times[k]);
}

TEST(Limit, DoorClosingBeforeTheRobotCanReachItIsInfeasible) {
  // Past the door means x >= 11 (its face at 10.5 plus the radius) when it appears: from x = 2
  // at 1 m/s that takes 9 s. A door at 8.5 s or 8.75 s closes first, and stays until 100 s.
  for (const double closes : {8.5, 8.75}) {
    const auto limit = computeLimit(doorScene(closes, 100, 20), 0, kSamples, 0, exactGrid());
    EXPECT_FALSE(limit.feasible) << "door at " << closes;
    EXPECT_TRUE(std::isnan(limit.time_to_goal));
  }
  // A door at 7 s is infeasible even for the optimistic bound: proven infeasible.
  SpaceTimeOptions optimistic = exactGrid();
  optimistic.bound = SpaceTimeOptions::Bound::Optimistic;
  optimistic.resolution = 0.02;
  optimistic.layer_stride = 10;
  EXPECT_FALSE(computeLimit(doorScene(7, 100, 20), 0, kSamples, 0, optimistic).feasible);
}

TEST(Limit, DoorTheRobotCanJustMake) {
  // Closing at 9.25 s, the robot at full speed is at x = 11.25 by then. The earliest arrival is
  // the straight run at full speed: the goal ball (radius 0.5) from 15.5 m away, 15.5 s.
  const auto limit = computeLimit(doorScene(9.25, 100, 20), 0, kSamples, 0, exactGrid());
  ASSERT_TRUE(limit.feasible);
  EXPECT_DOUBLE_EQ(limit.time_to_goal, 15.5);
  // The default grid (coarser, layers of several checks) is conservative: it finds it too, no
  // earlier than the truth and at most a step later.
  const auto coarse = computeLimit(doorScene(9.25, 100, 20), 0, kSamples);
  ASSERT_TRUE(coarse.feasible);
  EXPECT_GE(coarse.time_to_goal, 15.5);
  EXPECT_LE(coarse.time_to_goal, 16.0);
  // The optimistic bound can only be earlier.
  SpaceTimeOptions optimistic = exactGrid();
  optimistic.bound = SpaceTimeOptions::Bound::Optimistic;
  const auto upper = computeLimit(doorScene(9.25, 100, 20), 0, kSamples, 0, optimistic);
  ASSERT_TRUE(upper.feasible);
  EXPECT_LE(upper.time_to_goal, 15.5);
}

TEST(Limit, GapThatOpensLateNeedsWaiting) {
  // The door is there until 12 s (inclusive): the robot waits at x <= 9 (0.5 m from its face),
  // then covers the 8.5 m to the goal ball: 20.5 s. A 20 s horizon is too short.
  const auto limit = computeLimit(doorScene(0, 12, 25), 0, kSamples, 0, exactGrid());
  ASSERT_TRUE(limit.feasible);
  EXPECT_DOUBLE_EQ(limit.time_to_goal, 20.5);
  EXPECT_FALSE(computeLimit(doorScene(0, 12, 20), 0, kSamples, 0, exactGrid()).feasible);
  const auto coarse = computeLimit(doorScene(0, 12, 25), 0, kSamples);
  ASSERT_TRUE(coarse.feasible);
  EXPECT_GE(coarse.time_to_goal, 20.5);
  EXPECT_LE(coarse.time_to_goal, 21.5);
}

TEST(Limit, RetriesWithoutInflationThenProvesWhatItCan) {
  // The default grid's layers are half a second apart here, and the door's appearance at 9.25 s
  // falls between them, where the check is inflated by 0.25 m: the retry with a layer per check
  // finds the way.
  const auto just = computeLimit(doorScene(9.25, 100, 20), 0, kSamples);
  EXPECT_TRUE(just.feasible);
  EXPECT_EQ(just.searches, 2);
  // Closing at 5 s leaves no way even for the optimistic bound: proven infeasible.
  const auto shut = computeLimit(doorScene(5, 100, 20), 0, kSamples);
  EXPECT_FALSE(shut.feasible);
  EXPECT_TRUE(shut.proven_infeasible);
  EXPECT_EQ(shut.searches, 3);
}

// Runs the search directly (for its path) on a scene at run 0 with the episode's check times.
posh::graph::SpaceTimeResult solveScene(const std::shared_ptr<const posh::scene::Scene>& sc,
                                        SpaceTimeOptions options,
                                        posh::graph::SpaceTimeProblem* out_problem = nullptr) {
  static std::unique_ptr<posh::scene::DynamicScene> world;  // outlives the returned result
  static std::unique_ptr<posh::scene::SceneDistance> truth;
  world = std::make_unique<posh::scene::DynamicScene>(sc, 0);
  truth = std::make_unique<posh::scene::SceneDistance>(*world);
  posh::graph::SpaceTimeProblem p;
  p.dimension = sc->dimension();
  p.lower = sc->workspace.lower;
  p.upper = sc->workspace.upper;
  p.start = sc->start;
  p.goal = sc->goal;
  p.goal_tolerance = sc->robot.radius;
  p.robot_radius = sc->robot.radius;
  p.max_speed = sc->robot.max_speed;
  p.times = episodeCheckTimes(*sc, kSamples);
  p.arrival_stride = kSamples;
  options.path = true;
  posh::graph::SpaceTimeSearch search(*truth, options);
  auto r = search.solve(p);
  if (out_problem) *out_problem = p;
  return r;
}

// The path, interpolated linearly between layers, at every check time: inside the workspace,
// at least the radius from every obstacle, never faster than the limit, in the goal at the end.
void expectRealTrajectory(const std::shared_ptr<const posh::scene::Scene>& sc,
                          const posh::graph::SpaceTimeResult& r,
                          const posh::graph::SpaceTimeProblem& p) {
  ASSERT_TRUE(r.feasible);
  ASSERT_EQ(r.path.size(), r.path_times.size());
  ASSERT_GE(r.path.size(), 2u);
  const posh::scene::DynamicScene world(sc, 0);
  const posh::scene::SceneDistance truth(world);
  EXPECT_EQ(r.path.front(), sc->start);
  std::size_t seg = 0;
  for (const double t : p.times) {
    while (seg + 2 < r.path_times.size() && t > r.path_times[seg + 1]) ++seg;
    const double t0 = r.path_times[seg], t1 = r.path_times[seg + 1];
    const double s = std::clamp((t - t0) / (t1 - t0), 0.0, 1.0);
    const Eigen::Vector3d x = r.path[seg] + s * (r.path[seg + 1] - r.path[seg]);
    EXPECT_TRUE(sc->workspace.contains(x)) << "t = " << t;
    EXPECT_GE(truth.minDistance(x, t), sc->robot.radius - 1e-9) << "t = " << t;
  }
  for (std::size_t k = 0; k + 1 < r.path.size(); ++k) {
    const double v = (r.path[k + 1] - r.path[k]).norm() / (r.path_times[k + 1] - r.path_times[k]);
    EXPECT_LE(v, sc->robot.max_speed * (1 + 1e-6)) << "layer " << k;
  }
  EXPECT_LE((r.path.back() - sc->goal).norm(), sc->robot.radius + 1e-9);
}

TEST(Limit, ConservativePathsAreRealTrajectories) {
  // The default grid and the one computeLimit retries with (no inflation between checks): what
  // either finds is a real trajectory, and one of them finds one on each of these scenes.
  SpaceTimeOptions retry;
  retry.max_inflation_per_radius = 0.0;
  retry.reach_cells = 1.0;
  std::vector<std::shared_ptr<const posh::scene::Scene>> scenes = {doorScene(9.25, 100, 20),
                                                                   doorScene(0, 12, 25)};
  // A committed scene with a moving guard, and a 3D one.
  for (const char* file : {"/scenes/narrow_passage.yaml", "/scenes/pillars_3d.yaml"}) {
    scenes.push_back(std::make_shared<const posh::scene::Scene>(
        posh::scene::loadScene(std::string(POSH_SOURCE_DIR) + file)));
  }
  for (const auto& sc : scenes) {
    SCOPED_TRACE(sc->name);
    bool found = false;
    for (const SpaceTimeOptions& options : {SpaceTimeOptions{}, retry}) {
      posh::graph::SpaceTimeProblem p;
      const auto r = solveScene(sc, options, &p);
      if (!r.feasible) continue;
      found = true;
      expectRealTrajectory(sc, r, p);
    }
    EXPECT_TRUE(found);
  }
}

// Brute force over the same lattice (centres start + i h), one check time per layer: a plain
// BFS with a distance query per cell and time, no bitsets, blocks or dilation. Returns the
// earliest arrival at a step boundary, or NaN.
double bruteForce(const std::shared_ptr<const posh::scene::Scene>& sc, double h) {
  const posh::scene::DynamicScene world(sc, 0);
  const posh::scene::SceneDistance truth(world);
  const auto times = episodeCheckTimes(*sc, kSamples);
  const auto& ws = sc->workspace;
  const int bx = static_cast<int>(std::floor((sc->start.x() - ws.lower.x()) / h));
  const int by = static_cast<int>(std::floor((sc->start.y() - ws.lower.y()) / h));
  const int nx = bx + static_cast<int>(std::floor((ws.upper.x() - sc->start.x()) / h)) + 1;
  const int ny = by + static_cast<int>(std::floor((ws.upper.y() - sc->start.y()) / h)) + 1;
  const auto centre = [&](int x, int y) {
    return Eigen::Vector3d(sc->start.x() + (x - bx) * h, sc->start.y() + (y - by) * h, 0);
  };
  const double r = sc->robot.radius, tol = sc->robot.radius;
  const std::size_t K = times.size() - 1;
  // reach[k][cell]: reachable at layer k; then backwards, can still end in the goal.
  std::vector<std::vector<char>> reach(K + 1, std::vector<char>(nx * ny, 0));
  if (truth.minDistance(sc->start, 0) < r) return NAN;
  reach[0][by * nx + bx] = 1;
  for (std::size_t k = 0; k < K; ++k) {
    const double step = sc->robot.max_speed * (times[k + 1] - times[k]) * (1 + 1e-9);
    for (int y = 0; y < ny; ++y) {
      for (int x = 0; x < nx; ++x) {
        if (truth.minDistance(centre(x, y), times[k + 1]) < r) continue;
        for (int y2 = 0; y2 < ny && !reach[k + 1][y * nx + x]; ++y2) {
          for (int x2 = 0; x2 < nx; ++x2) {
            if (reach[k][y2 * nx + x2] && (centre(x, y) - centre(x2, y2)).norm() <= step) {
              reach[k + 1][y * nx + x] = 1;
              break;
            }
          }
        }
      }
    }
  }
  std::vector<char> good(nx * ny, 0);
  bool any = false;
  for (int c = 0; c < nx * ny; ++c) {
    good[c] = reach[K][c] && (centre(c % nx, c / nx) - sc->goal).norm() <= tol;
    any = any || good[c];
  }
  if (!any) return NAN;
  double arrival = times[K];
  for (std::size_t k = K; k-- > 0;) {
    const double step = sc->robot.max_speed * (times[k + 1] - times[k]) * (1 + 1e-9);
    std::vector<char> prev(nx * ny, 0);
    for (int c = 0; c < nx * ny; ++c) {
      if (!reach[k][c]) continue;
      for (int c2 = 0; c2 < nx * ny && !prev[c]; ++c2) {
        if (good[c2] && (centre(c % nx, c / nx) - centre(c2 % nx, c2 / nx)).norm() <= step) {
          prev[c] = 1;
        }
      }
      if (prev[c] && k % kSamples == 0 && (centre(c % nx, c / nx) - sc->goal).norm() <= tol) {
        arrival = times[k];
      }
    }
    good.swap(prev);
  }
  return arrival;
}

TEST(Limit, AgreesWithBruteForce) {
  // Small worlds with a bouncing and a randomly accelerating obstacle across the route.
  for (const int seed : {1, 2, 3}) {
    const std::string yaml =
        "name: small\n"
        "workspace: {dimension: 2, lower: [0, 0], upper: [3, 2]}\n"
        "robot: {radius: 0.2, max_speed: 2.0}\n"
        "start: [0.3, 1.0]\n"
        "goal: [2.7, 1.0]\n"
        "horizon: {duration: 2.0, dt: 0.5}\n"
        "noise: {execution: 0, localization: 0}\n"
        "seed: " +
        std::to_string(seed) +
        "\n"
        "obstacles:\n"
        "  - {name: post, shape: circle, radius: 0.3, center: [1.5, 1.6]}\n"
        "  - name: guard\n"
        "    shape: box\n"
        "    size: [0.3, 0.8]\n"
        "    center: [1.5, 0.6]\n"
        "    motion: {type: bounce, velocity: [0, " +
        std::to_string(0.5 * seed) +
        "], lower: [1.5, 0.4], upper: [1.5, 1.6]}\n"
        "  - name: drifter\n"
        "    shape: circle\n"
        "    radius: 0.2\n"
        "    center: [2.2, 1.0]\n"
        "    motion: {type: random_acceleration, initial_velocity: [0, 0.5],"
        " max_acceleration: 2, max_speed: 1}\n";
    auto sc = std::make_shared<const posh::scene::Scene>(posh::scene::parseScene(yaml));
    SpaceTimeOptions o;
    o.layer_stride = 1;
    o.resolution = 0.05;
    const auto limit = computeLimit(sc, 0, kSamples, 0, o);
    const double brute = bruteForce(sc, 0.05);
    SCOPED_TRACE("seed " + std::to_string(seed));
    EXPECT_EQ(limit.feasible, !std::isnan(brute));
    if (limit.feasible && !std::isnan(brute)) {
      EXPECT_DOUBLE_EQ(limit.time_to_goal, brute);
    }
  }
}

TEST(Limit, StartInCollisionIsInfeasible) {
  // The door present from 0 over the start? Put the start inside the wall instead.
  const std::string yaml =
      "name: blocked\n"
      "workspace: {dimension: 2, lower: [0, 0], upper: [10, 10]}\n"
      "robot: {radius: 0.5, max_speed: 1.0}\n"
      "start: [5, 5]\n"
      "goal: [9, 9]\n"
      "horizon: {duration: 10, dt: 0.5}\n"
      "noise: {execution: 0, localization: 0}\n"
      "obstacles:\n"
      "  - {name: block, shape: circle, radius: 1, center: [5, 5.5]}\n";
  auto sc = std::make_shared<const posh::scene::Scene>(posh::scene::parseScene(yaml));
  EXPECT_FALSE(computeLimit(sc, 0, kSamples).feasible);
}

TEST(Limit, BadProblemsAreRefusedByName) {
  auto sc = doorScene(9.25, 100, 20);
  const posh::scene::DynamicScene world(sc, 0);
  const posh::scene::SceneDistance truth(world);
  posh::graph::SpaceTimeSearch search(truth);
  posh::graph::SpaceTimeProblem p;
  p.lower = sc->workspace.lower;
  p.upper = sc->workspace.upper;
  p.start = sc->start;
  p.goal = sc->goal;
  p.robot_radius = 0.5;
  p.max_speed = 1.0;
  p.times = {0.0, 0.5, 0.5};
  try {
    search.solve(p);
    FAIL() << "non-increasing times accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("times"), std::string::npos) << e.what();
  }
  p.times = {0.0, 0.5};
  p.max_speed = 0.0;
  EXPECT_THROW(search.solve(p), std::invalid_argument);
  p.max_speed = 1.0;
  p.dimension = 3;
  EXPECT_THROW(search.solve(p), std::invalid_argument);
}

}  // namespace
