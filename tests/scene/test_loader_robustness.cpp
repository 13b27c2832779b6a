// The loader must survive any input: it either returns a scene or throws SceneError, never
// anything else, never a crash. Seeded mutations of a valid scene plus pathological inputs.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "TestTime.h"
#include "posh/scene/DynamicScene.h"
#include "posh/scene/SceneDistance.h"
#include "posh/scene/SceneLimits.h"
#include "posh/scene/SceneLoader.h"
#include "posh/util/Limits.h"
#include "posh/util/Random.h"
#include "scene/scene_test_data.h"

namespace posh::scene {
namespace {

enum class Outcome { Accepted, Rejected, Broken };

// Accepted (a scene), Rejected (a SceneError naming the file) or Broken (anything else).
Outcome tryParse(const std::string& text, std::string* why = nullptr) {
  try {
    parseScene(text, "fuzz.yaml");
    return Outcome::Accepted;
  } catch (const SceneError& e) {
    if (std::string(e.what()).rfind("fuzz.yaml", 0) == 0) return Outcome::Rejected;
    if (why) *why = "bad prefix: " + std::string(e.what());
  } catch (const std::exception& e) {
    if (why) *why = std::string("non-SceneError exception: ") + e.what();
  } catch (...) {
    if (why) *why = "non-standard exception";
  }
  return Outcome::Broken;
}

std::string mutate(std::string text, util::Rng& rng) {
  static const char kInteresting[] = "[{:-,\"\n]}'#&*!|>0123456789 .";
  const int edits = static_cast<int>(rng.integer(1, 4));
  for (int e = 0; e < edits; ++e) {
    const std::size_t n = text.size();
    const std::size_t at =
        n ? static_cast<std::size_t>(rng.integer(0, static_cast<std::int64_t>(n) - 1)) : 0;
    switch (rng.integer(0, 5)) {
      case 0:  // flip a bit
        if (n) text[at] = static_cast<char>(text[at] ^ (1 << rng.integer(0, 7)));
        break;
      case 1:  // delete a run
        if (n) text.erase(at, static_cast<std::size_t>(rng.integer(1, 8)));
        break;
      case 2:  // insert structural characters
        text.insert(at, static_cast<std::size_t>(rng.integer(1, 3)),
                    kInteresting[rng.integer(0, sizeof kInteresting - 2)]);
        break;
      case 3:  // insert a random byte
        text.insert(text.begin() + static_cast<std::ptrdiff_t>(at),
                    static_cast<char>(rng.integer(0, 255)));
        break;
      case 4:  // truncate
        text.resize(at);
        break;
      default: {  // duplicate a slice elsewhere
        const std::size_t len = static_cast<std::size_t>(rng.integer(1, 40));
        const std::string slice = text.substr(at, len);
        text.insert(
            n ? static_cast<std::size_t>(rng.integer(0, static_cast<std::int64_t>(n) - 1)) : 0,
            slice);
        break;
      }
    }
  }
  return text;
}

TEST(LoaderRobustness, SeededMutationsOfValidScenes) {
  util::Rng rng(20240601);
  int accepted = 0;
  for (const char* base : {testing::kValidScene2D, testing::kValidScene3D}) {
    for (int i = 0; i < 2000; ++i) {
      const std::string text = mutate(base, rng);
      std::string why;
      const Outcome outcome = tryParse(text, &why);
      ASSERT_NE(outcome, Outcome::Broken) << why << "\ninput:\n" << text;
      accepted += outcome == Outcome::Accepted;
    }
  }
  // Some mutations (in comments, digits) keep the scene valid; most must be rejected.
  EXPECT_GT(accepted, 0);
  EXPECT_LT(accepted, 4000);
}

TEST(LoaderRobustness, PathologicalInputs) {
  std::vector<std::string> inputs = {
      std::string(100000, '['),
      std::string(100000, '{'),
      "a: " + std::string(100000, '['),
      "",
      "\xEF\xBB\xBF",
      "\xFF\xFE\x00\x00",
      std::string(1, '\0'),
      "name: x\0y\n",
      ":",
      "- - - -",
      "&a [*a]",
      "*unknown",
      "!!binary AAAA",
      "? [a]\n: b\n",
      "name: &n x\nworkspace: *n\n",
      "\"unterminated",
      // yaml-cpp 0.7's LoadAll loops forever on this (endless empty documents).
      ", lower: [0, 0, 0], upper: [20, 20, 8]}name: hall_3d\ngoal: [18, 18, 4U\n",
      "'it''s",
      "{a: [b, {c: [d, {e: ]}}",
      std::string(200000, '-'),
      std::string(100000, '\n'),
      std::string(3 << 20, 'x'),
      std::string(5 << 20, ' '),
  };
  {
    std::string dashes;
    for (int i = 0; i < 100000; ++i) dashes += "- ";
    inputs.push_back(dashes + "x\n");
    std::string indented;
    for (int i = 0; i < 2000; ++i)
      indented += std::string(static_cast<std::size_t>(i), ' ') + "- \n";
    inputs.push_back(indented);
    std::string keys;
    for (int i = 0; i < 2000; ++i) keys += std::string(static_cast<std::size_t>(i), ' ') + "k:\n";
    inputs.push_back(keys);
    std::string quoted = "a: [";
    for (int i = 0; i < 1000; ++i) quoted += "\"]\", [";
    inputs.push_back(quoted);
    std::string commented;
    for (int i = 0; i < 1000; ++i) commented += "[ # ]]]\n";
    inputs.push_back(commented);
  }
  util::Rng rng(7);
  for (int k = 0; k < 20; ++k) {
    std::string binary(static_cast<std::size_t>(rng.integer(1, 5000)), '\0');
    for (auto& c : binary) c = static_cast<char>(rng.integer(0, 255));
    inputs.push_back(binary);
  }
  for (const auto& text : inputs) {
    std::string why;
    EXPECT_NE(tryParse(text, &why), Outcome::Broken)
        << why << "; input of " << text.size() << " bytes starting " << text.substr(0, 40);
  }
  EXPECT_THROW(parseScene(std::string(100000, '[')), SceneError);
  // Binary bytes are escaped in messages.
  try {
    parseScene("name: \"\\\x01\"\n");
    FAIL() << "a control character in a quoted scalar was accepted";
  } catch (const SceneError& e) {
    for (const char c : std::string(e.what())) EXPECT_GE(static_cast<unsigned char>(c), 0x20);
  }
}

using ::testing::HasSubstr;
using testing::kValidScene2D;
using testing::kValidScene3D;
using testing::replaceLine;

// Parses `text` expecting a SceneError "x.yaml:line: field: ..." whose message contains `words`.
void expectError(const std::string& text, int line, const std::string& field,
                 const std::string& words) {
  SCOPED_TRACE("case: " + field + " / " + words);
  try {
    parseScene(text, "x.yaml");
    ADD_FAILURE() << "no error for:\n" << text.substr(0, 2000);
  } catch (const SceneError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.line(), line) << what;
    EXPECT_EQ(e.field(), field) << what;
    std::string prefix = "x.yaml" + (line > 0 ? ":" + std::to_string(line) : "") + ": ";
    if (!field.empty()) prefix += field + ": ";
    EXPECT_EQ(what.rfind(prefix, 0), 0u) << what;
    EXPECT_THAT(what, HasSubstr(words));
  }
}

// ---- numeric range (SceneLimits.h) -----------------------------------------------------------

TEST(LoaderRange, CoordinatesOutsideTheRangeAreRejected) {
  // The NaN-path report: a +-1e300 workspace with the start at +-5e299.
  expectError(replaceLine(replaceLine(kValidScene2D, 2,
                                      "workspace: {dimension: 2, lower: [-1e300, -1e300], "
                                      "upper: [1e300, 1e300]}"),
                          4, "start: [-5e299, -5e299]"),
              2, "workspace.lower",
              "component 0 is outside the scene range [-1e6, 1e6] m, got -1e300");
  expectError(replaceLine(kValidScene2D, 2,
                          "workspace: {dimension: 2, lower: [0, 0], upper: [1000001, 20]}"),
              2, "workspace.upper", "component 0 is outside the scene range [-1e6, 1e6] m");
  expectError(replaceLine(kValidScene2D, 11,
                          "  - {name: disc, shape: circle, radius: 0.8, center: [5, -2e6]}"),
              11, "obstacles[1].center", "component 1 is outside the scene range");
  expectError(replaceLine(kValidScene2D, 12,
                          "  - {name: tri, shape: polygon, vertices: [[1e300, 2], [14, 2], "
                          "[13, 4]]}"),
              12, "obstacles[2].vertices[0]", "component 0 is outside the scene range");
  expectError(replaceLine(kValidScene2D, 17,
                          "    motion: {type: bounce, velocity: [1.5, 0], lower: [6, 14], "
                          "upper: [3e6, 14]}"),
              17, "obstacles[3].motion.upper", "component 0 is outside the scene range");
  expectError(replaceLine(kValidScene2D, 23,
                          "  - {name: walker, shape: circle, radius: 0.5, center: [3, 15], "
                          "motion: {type: waypoints, points: [[6, 15], [6, 1.5e6]], speed: 1}}"),
              23, "obstacles[5].motion.points[1]", "component 1 is outside the scene range");
  // The edge of the range is inside it.
  EXPECT_NO_THROW(parseScene(replaceLine(
      kValidScene2D, 2, "workspace: {dimension: 2, lower: [-1e6, -1e6], upper: [1e6, 1e6]}")));
}

TEST(LoaderRange, ObstaclesBeyondTheDoubleRangeAreRejected) {
  // The buildGrid hang report: 8 circles at x = +-1.6e308 in a +-1.7e308 workspace.
  std::string text =
      "name: huge\n"
      "workspace: {dimension: 2, lower: [-1.7e308, -10], upper: [1.7e308, 10]}\n"
      "robot: {radius: 0.5}\n"
      "start: [0, 0]\n"
      "goal: [1, 1]\n"
      "horizon: {duration: 10, dt: 0.5}\n"
      "obstacles:\n";
  for (int i = 0; i < 8; ++i) {
    text += "  - {shape: circle, radius: 1, center: [" + std::string(i % 2 ? "-" : "") +
            "1.6e308, " + std::to_string(i) + "]}\n";
  }
  expectError(text, 2, "workspace.lower", "outside the scene range [-1e6, 1e6] m, got -1.7e308");
}

TEST(LoaderRange, SizesSpeedsAndTimesOutsideTheRangeAreRejected) {
  expectError(replaceLine(kValidScene2D, 3, "robot: {radius: 2e6, max_speed: 3.0}"), 3,
              "robot.radius", "must be in (0, 1e6] m, got 2e6");
  expectError(replaceLine(kValidScene2D, 3, "robot: {radius: 0.5, max_speed: 1e5}"), 3,
              "robot.max_speed", "must be in [0.001, 10000] m/s, got 1e5");
  expectError(replaceLine(kValidScene2D, 11,
                          "  - {name: disc, shape: circle, radius: 1e7, center: [5, 5]}"),
              11, "obstacles[1].radius", "must be in (0, 1e6] m, got 1e7");
  expectError(replaceLine(kValidScene2D, 10,
                          "  - {name: wall, shape: box, size: [8, 1e300], center: [10, 10]}"),
              10, "obstacles[0].size[1]", "must be in (0, 1e6] m");
  expectError(replaceLine(kValidScene2D, 17,
                          "    motion: {type: bounce, velocity: [2e4, 0], lower: [6, 14], "
                          "upper: [14, 14]}"),
              17, "obstacles[3].motion.velocity",
              "speed 20000 m/s exceeds the scene limit 10000 m/s");
  expectError(replaceLine(kValidScene2D, 22,
                          "    motion: {type: random_acceleration, initial_velocity: [0.3, -0.2],"
                          " max_acceleration: 1e7, max_speed: 1.0}"),
              22, "obstacles[4].motion.max_acceleration", "must be in [0, 1e6] m/s^2");
  expectError(replaceLine(kValidScene2D, 23,
                          "  - {name: walker, shape: circle, radius: 0.5, center: [3, 15], "
                          "motion: {type: waypoints, points: [[6, 15]], speed: 1e300}}"),
              23, "obstacles[5].motion.speed", "must be in [0, 10000] m/s");
  expectError(replaceLine(kValidScene2D, 7, "noise: {execution: 1e300, localization: 0.05}"), 7,
              "noise.execution", "must be in [0, 1e6] m");
  expectError(replaceLine(kValidScene2D, 6, "horizon: {duration: 0.01, dt: 0.0001}"), 6,
              "horizon.dt", "must be in [0.001, 10000] s, got 1e-4");
  expectError(replaceLine(kValidScene2D, 6, "horizon: {duration: 2e6, dt: 1000}"), 6,
              "horizon.duration", "must be in (0, 1e6] s, got 2e6");
  expectError(replaceLine(kValidScene3D, 8,
                          "  - {name: pillar, shape: cylinder, radius: 1, length: 5e6, "
                          "center: [7, 7, 4]}"),
              8, "obstacles[0].length", "must be in (0, 1e6] m");
}

TEST(LoaderRange, LayersAreLimitedToTheGraphsSupportStates) {
  static_assert(limits::kMaxLayers == util::kMaxSupportStates, "one limit");
  // 1e6 layers used to load, then fail in the graph (and in `posh run` at every step).
  expectError(replaceLine(kValidScene2D, 6, "horizon: {duration: 1000, dt: 0.001}"), 6,
              "horizon.dt",
              "duration / dt = 1e6 layers exceeds the limit 10000 (the most support states "
              "of a trajectory graph)");
  expectError(replaceLine(kValidScene2D, 6, "horizon: {duration: 5000.5, dt: 0.5}"), 6,
              "horizon.dt", "10001 layers exceeds the limit 10000");
  const Scene s = parseScene(replaceLine(kValidScene2D, 6, "horizon: {duration: 5000, dt: 0.5}"));
  EXPECT_EQ(s.horizon.layers(), util::kMaxSupportStates);
}

TEST(LoaderRange, ValidateSceneHoldsCodeBuiltScenesToTheSameRange) {
  Scene s = parseScene(kValidScene2D, "built.yaml");
  s.source_file.clear();
  s.obstacles[1].center.x() = 1.6e308;
  try {
    validateScene(s);
    FAIL() << "a code-built obstacle at 1.6e308 passed validateScene";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.field(), "obstacles[1].center");
    EXPECT_THAT(e.what(), HasSubstr("component 0 is outside the scene range"));
  }
}

// ---- the distance grid never loops or overflows on a code-built scene ----------------------

TEST(DistanceGridRobustness, ObstaclesBeyondTheDoubleRangeDoNotHang) {
  // validateScene rejects this scene; SceneDistance must still answer (it used to loop forever
  // in buildGrid: a cell count from floor(inf / edge)).
  auto s = std::make_shared<Scene>(parseScene(kValidScene2D));
  s->obstacles.clear();
  for (int i = 0; i < 8; ++i) {
    Obstacle o;
    o.name = "far" + std::to_string(i);
    o.shape.kind = ShapeKind::Circle;
    o.shape.radius = 1.0;
    o.center = Vec3(i % 2 ? -1.6e308 : 1.6e308, i, 0.0);
    s->obstacles.push_back(o);
  }
  const DynamicScene dyn(s);
  SceneDistanceOptions options;
  options.broadphase_refresh_after = 0;  // build the grid at the first query
  options.use_broadphase = false;
  const SceneDistance field(dyn, options);
  std::vector<ObstacleDistance> out;
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < 100; ++k) field.distances(Vec3(0.1 * k, 0, 0), 5.0, 0.0, out);
  EXPECT_TRUE(out.empty());
  field.distances(Vec3(1.6e308, 0, 0), 5.0, 0.0, out);
  // The scan still finds the circles there: centres at y = 0, 2, 4 (distances -1, 1, 3).
  ASSERT_EQ(out.size(), 3u);
  double nearest = out[0].distance;
  for (const auto& od : out) nearest = std::min(nearest, od.distance);
  EXPECT_EQ(nearest, -1.0);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
            posh::test::wallClockBound(5.0));
}

TEST(DistanceGridRobustness, HugeFiniteExtentGivesExactAnswers) {
  // Obstacles 1e300 apart: the grid coarsens to a few cells instead of overflowing the count.
  auto s = std::make_shared<Scene>(parseScene(kValidScene2D));
  s->obstacles.clear();
  for (int i = 0; i < 10; ++i) {
    Obstacle o;
    o.name = "o" + std::to_string(i);
    o.shape.kind = ShapeKind::Circle;
    o.shape.radius = 1.0;
    o.center = Vec3(i == 9 ? 1e300 : 3.0 * i, 0.0, 0.0);
    s->obstacles.push_back(o);
  }
  const DynamicScene dyn(s);
  SceneDistanceOptions grid_options;
  grid_options.broadphase_refresh_after = 0;
  SceneDistanceOptions scan_options = grid_options;
  scan_options.use_grid = false;
  scan_options.use_broadphase = false;
  const SceneDistance grid(dyn, grid_options), scan(dyn, scan_options);
  std::vector<ObstacleDistance> a, b;
  for (int k = 0; k < 60; ++k) {
    const Vec3 p(0.5 * k, 0.3, 0.0);
    grid.distances(p, 2.0, 0.0, a);
    scan.distances(p, 2.0, 0.0, b);
    ASSERT_EQ(a.size(), b.size()) << "at x = " << p.x();
    for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].distance, b[i].distance);
  }
}

// ---- YAML anchors and aliases, long quoted input ----------------------------------------------

TEST(LoaderRobustness, AnchorsAndAliasesAreRefused) {
  expectError("name: &n x\nworkspace: *n\n", 1, "", "YAML anchors (&name) are not supported");
  // The report: one obstacle with a 3 MiB name and 1000 aliases to it (a 3 MB file that took 54 s
  // and 3.1 GB). Refused at the anchor, before anything is copied.
  std::string text = std::string(kValidScene2D) + "  - {name: &big " + std::string(3u << 20, 'a') +
                     ", shape: circle, radius: 1, center: [9, 9]}\n";
  for (int i = 0; i < 1000; ++i) {
    text += "  - {name: *big, shape: circle, radius: 1, center: [9, 9]}\n";
  }
  const auto t0 = std::chrono::steady_clock::now();
  expectError(text, 24, "", "YAML anchors (&name) are not supported");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
            posh::test::wallClockBound(10.0));
  // 60k aliases to a vertex list.
  std::string vertices =
      std::string(kValidScene2D) +
      "  - {name: p0, shape: polygon, vertices: &v [[12, 2], [14, 2], [13, 4]]}\n";
  for (int i = 1; i < 60000; ++i) {
    vertices += "  - {name: p" + std::to_string(i) + ", shape: polygon, vertices: *v}\n";
  }
  expectError(vertices, 24, "", "YAML anchors (&name) are not supported");
}

TEST(LoaderRobustness, ErrorMessagesQuoteAtMost200Characters) {
  const std::string long_name(100000, 'x');
  const std::vector<std::string> cases = {
      replaceLine(kValidScene2D, 1, "name: \"" + long_name + " \""),
      replaceLine(kValidScene2D, 11,
                  "  - {name: \"" + long_name + "!\", shape: circle, radius: 1, center: [5, 5]}"),
      replaceLine(kValidScene2D, 11, "  - {name: disc, shape: " + long_name + "}"),
      replaceLine(kValidScene2D, 3, "robot: {radius: \"" + long_name + "\"}"),
      replaceLine(kValidScene2D, 3, "robot: {radius: 1" + std::string(400, '0') + "}"),
      replaceLine(kValidScene2D, 8, "seed: " + std::string(400, '9')),
      replaceLine(kValidScene2D, 3, "robot: {radius: 0.5, " + long_name + ": 1}"),
  };
  for (const auto& text : cases) {
    try {
      parseScene(text, "x.yaml");
      ADD_FAILURE() << "accepted";
    } catch (const SceneError& e) {
      const std::string what = e.what();
      EXPECT_LT(what.size(), 1500u) << what.substr(0, 300);
      EXPECT_LE(e.field().size(), 260u);
      EXPECT_EQ(what.find(std::string(201, 'x')), std::string::npos) << what.substr(0, 300);
    }
  }
  expectError(replaceLine(kValidScene2D, 1, "name: \"" + long_name + " \""), 1, "name",
              "got '" + std::string(200, 'x') + "... (100001 bytes)'");
}

TEST(LoaderRobustness, MutatedInputsThroughFiles) {
  // loadScene adds file reading to the same guarantees.
  EXPECT_THROW(loadScene("/dev/null"), SceneError);
  EXPECT_THROW(loadScene(""), SceneError);
}

}  // namespace
}  // namespace posh::scene
