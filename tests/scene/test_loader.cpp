// Strict YAML loading: a valid scene, the round trip through toYaml, and one check per error
// class asserting the "file:line: field: message" form.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "posh/scene/SceneLoader.h"
#include "scene/scene_test_data.h"

namespace posh::scene {
namespace {

using ::testing::HasSubstr;
using testing::joinLines;
using testing::kValidScene2D;
using testing::kValidScene3D;
using testing::replaceLine;

const std::string kFile = "scenes/x.yaml";

// Parses `text` expecting a SceneError at `line` on `field` whose message contains `words`.
void expectError(const std::string& text, int line, const std::string& field,
                 const std::string& words) {
  SCOPED_TRACE("case: " + field + " / " + words);
  try {
    parseScene(text, kFile);
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const SceneError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.file(), kFile) << what;
    EXPECT_EQ(e.line(), line) << what;
    EXPECT_EQ(e.field(), field) << what;
    std::string prefix = kFile + (line > 0 ? ":" + std::to_string(line) : "") + ": ";
    if (!field.empty()) prefix += field + ": ";
    EXPECT_EQ(what.rfind(prefix, 0), 0u) << what;
    EXPECT_THAT(what, HasSubstr(words));
  }
}

class TempFile {
 public:
  explicit TempFile(const std::string& content) {
    char pattern[] = "/tmp/posh_scene_test_XXXXXX";
    const int fd = mkstemp(pattern);
    path_ = pattern;
    if (fd >= 0) close(fd);
    std::ofstream(path_, std::ios::binary) << content;
  }
  ~TempFile() { std::remove(path_.c_str()); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

void expectNear(const Vec3& a, const Vec3& b, double tol = 1e-12) {
  EXPECT_LE((a - b).norm(), tol) << a.transpose() << " vs " << b.transpose();
}

void expectEqualScenes(const Scene& a, const Scene& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.workspace.dimension, b.workspace.dimension);
  EXPECT_EQ(a.workspace.lower, b.workspace.lower);
  EXPECT_EQ(a.workspace.upper, b.workspace.upper);
  EXPECT_EQ(a.robot.radius, b.robot.radius);
  EXPECT_EQ(a.robot.max_speed, b.robot.max_speed);
  EXPECT_EQ(a.start, b.start);
  EXPECT_EQ(a.goal, b.goal);
  EXPECT_EQ(a.horizon.duration, b.horizon.duration);
  EXPECT_EQ(a.horizon.dt, b.horizon.dt);
  EXPECT_EQ(a.noise.execution, b.noise.execution);
  EXPECT_EQ(a.noise.localization, b.noise.localization);
  EXPECT_EQ(a.seed, b.seed);
  ASSERT_EQ(a.obstacles.size(), b.obstacles.size());
  for (std::size_t i = 0; i < a.obstacles.size(); ++i) {
    SCOPED_TRACE("obstacle " + std::to_string(i));
    const Obstacle& x = a.obstacles[i];
    const Obstacle& y = b.obstacles[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.shape.kind, y.shape.kind);
    EXPECT_EQ(x.shape.radius, y.shape.radius);
    EXPECT_EQ(x.shape.size, y.shape.size);
    EXPECT_EQ(x.shape.length, y.shape.length);
    ASSERT_EQ(x.shape.vertices.size(), y.shape.vertices.size());
    for (std::size_t k = 0; k < x.shape.vertices.size(); ++k) {
      EXPECT_LE((x.shape.vertices[k] - y.shape.vertices[k]).norm(), 1e-12);
    }
    // Angles are recovered from the rotation matrix and polygon centroids recomputed: equal to
    // the last bits or nearly.
    expectNear(x.center, y.center);
    EXPECT_LE((x.rotation - y.rotation).norm(), 1e-12);
    EXPECT_EQ(x.motion.kind, y.motion.kind);
    EXPECT_EQ(x.motion.velocity, y.motion.velocity);
    EXPECT_EQ(x.motion.lower, y.motion.lower);
    EXPECT_EQ(x.motion.upper, y.motion.upper);
    EXPECT_EQ(x.motion.initial_velocity, y.motion.initial_velocity);
    EXPECT_EQ(x.motion.max_acceleration, y.motion.max_acceleration);
    EXPECT_EQ(x.motion.max_speed, y.motion.max_speed);
    EXPECT_EQ(x.motion.points, y.motion.points);
    EXPECT_EQ(x.motion.speed, y.motion.speed);
  }
}

// ---- valid scenes ------------------------------------------------------------------------------

TEST(Loader, ReadsEveryFieldOfA2DScene) {
  const Scene s = parseScene(kValidScene2D, kFile);
  EXPECT_EQ(s.name, "test_scene");
  EXPECT_EQ(s.source_file, "");
  EXPECT_EQ(s.dimension(), 2);
  EXPECT_EQ(s.workspace.upper, Vec3(20, 20, 0));
  EXPECT_EQ(s.robot.radius, 0.5);
  EXPECT_EQ(s.start, Vec3(1, 1, 0));
  EXPECT_EQ(s.horizon.layers(), 20);
  EXPECT_EQ(s.noise.localization, 0.05);
  EXPECT_EQ(s.seed, 7u);
  ASSERT_EQ(s.obstacles.size(), 6u);
  const Obstacle& wall = s.obstacles[0];
  EXPECT_EQ(wall.shape.kind, ShapeKind::Box2D);
  EXPECT_EQ(wall.shape.size, Vec3(8, 1, 0));
  EXPECT_EQ(wall.line, 10);
  EXPECT_LE((wall.rotation - Eigen::Matrix3d(Eigen::AngleAxisd(0.1, Vec3::UnitZ()))).norm(), 1e-15);
  const Obstacle& tri = s.obstacles[2];
  EXPECT_EQ(tri.shape.kind, ShapeKind::Polygon);
  expectNear(tri.center, Vec3(13, 8.0 / 3.0, 0));
  const Obstacle& guard = s.obstacles[3];
  EXPECT_EQ(guard.line, 13);
  EXPECT_EQ(guard.motion.kind, MotionKind::Bounce);
  EXPECT_EQ(guard.motion.velocity, Vec3(1.5, 0, 0));
  EXPECT_EQ(guard.motion.upper, Vec3(14, 14, 0));
  EXPECT_EQ(s.obstacles[4].motion.kind, MotionKind::RandomAcceleration);
  EXPECT_EQ(s.obstacles[4].motion.initial_velocity, Vec3(0.3, -0.2, 0));
  EXPECT_EQ(s.obstacles[5].motion.kind, MotionKind::Waypoints);
  ASSERT_EQ(s.obstacles[5].motion.points.size(), 2u);
  EXPECT_EQ(s.obstacles[5].motion.points[1], Vec3(6, 18, 0));
  EXPECT_NO_THROW(validateScene(s));
}

TEST(Loader, ReadsA3DSceneWithRollPitchYaw) {
  const Scene s = parseScene(kValidScene3D, kFile);
  EXPECT_EQ(s.dimension(), 3);
  EXPECT_EQ(s.robot.max_speed, 3.0);  // default
  EXPECT_EQ(s.seed, 0u);              // default
  EXPECT_EQ(s.noise.execution, 0.0);  // default
  EXPECT_EQ(s.obstacles[0].shape.kind, ShapeKind::Cylinder);
  EXPECT_EQ(s.obstacles[2].shape.kind, ShapeKind::Capsule);
  // R = Rz(yaw) Ry(pitch) Rx(roll), written out.
  const double r = 0.1, p = 0.2, y = -0.785398;
  Eigen::Matrix3d rx, ry, rz;
  rx << 1, 0, 0, 0, std::cos(r), -std::sin(r), 0, std::sin(r), std::cos(r);
  ry << std::cos(p), 0, std::sin(p), 0, 1, 0, -std::sin(p), 0, std::cos(p);
  rz << std::cos(y), -std::sin(y), 0, std::sin(y), std::cos(y), 0, 0, 0, 1;
  EXPECT_LE((s.obstacles[1].rotation - rz * ry * rx).norm(), 1e-14);
  EXPECT_EQ(s.obstacles[4].motion.initial_velocity, Vec3(-0.5, 0.3, 0.1));
}

TEST(Loader, ToYamlRoundTrips) {
  for (const char* text : {kValidScene2D, kValidScene3D}) {
    const Scene a = parseScene(text, kFile);
    const std::string yaml = toYaml(a);
    Scene b;
    ASSERT_NO_THROW(b = parseScene(yaml, "roundtrip.yaml")) << yaml;
    expectEqualScenes(a, b);
  }
  // Awkward numbers survive with full precision.
  Scene s = parseScene(kValidScene2D, kFile);
  s.robot.radius = 0.1 + 0.2;
  s.horizon.dt = 0.1;
  s.horizon.duration = 0.3;
  s.start = Vec3(1.0 / 3.0, 2e-7, 0);
  s.obstacles[1].shape.radius = 1e-3 * M_PI;
  s.obstacles[0].rotation = Eigen::AngleAxisd(-2.5, Vec3::UnitZ()).toRotationMatrix();
  s.seed = 18446744073709551615ull;
  validateScene(s);
  const Scene back = parseScene(toYaml(s));
  expectEqualScenes(s, back);
  // Polygons written in world coordinates keep their shape.
  EXPECT_THAT(toYaml(s), HasSubstr("vertices: [[12, 2], [14, 2], [13, 4]]"));
}

TEST(Loader, OptionalSectionsMayBeAbsentOrEmpty) {
  const std::string no_obstacles = joinLines(
      {"name: empty", "workspace: {dimension: 2, lower: [0, 0], upper: [5, 5]}",
       "robot: {radius: 0.5}", "start: [1, 1]", "goal: [4, 4]", "horizon: {duration: 2, dt: 0.5}"});
  EXPECT_TRUE(parseScene(no_obstacles).obstacles.empty());
  EXPECT_TRUE(parseScene(no_obstacles + "obstacles: []\n").obstacles.empty());
  EXPECT_TRUE(parseScene(no_obstacles + "obstacles:\n").obstacles.empty());
  EXPECT_EQ(parseScene(no_obstacles + "noise: {execution: 0.1}\n").noise.localization, 0.0);
  // Obstacle names default to obstacle_<index>; comments, block style and a BOM are fine.
  const Scene s = parseScene(replaceLine(kValidScene2D, 11,
                                         "  # a comment\n  - shape: circle\n    radius: 0.8\n"
                                         "    center: [5, 5]  # trailing comment"));
  EXPECT_EQ(s.obstacles[1].name, "obstacle_1");
  EXPECT_EQ(parseScene("\xEF\xBB\xBF" + std::string(kValidScene2D)).name, "test_scene");
}

TEST(Loader, PolygonsInEitherOrientationAreStoredCounterClockwiseAroundTheCentroid) {
  const std::string ccw = "[[12, 2], [14, 2], [14, 4], [12, 5]]";
  const std::string cw = "[[12, 5], [14, 4], [14, 2], [12, 2]]";
  Scene a, b;
  for (auto [text, scene] : {std::pair{ccw, &a}, std::pair{cw, &b}}) {
    *scene = parseScene(
        replaceLine(kValidScene2D, 12, "  - {name: tri, shape: polygon, vertices: " + text + "}"));
  }
  const Obstacle& pa = a.obstacles[2];
  const Obstacle& pb = b.obstacles[2];
  expectNear(pa.center, Vec3(13, 3.25, 0));
  expectNear(pb.center, Vec3(13, 3.25, 0));
  ASSERT_EQ(pa.shape.vertices.size(), 4u);
  double area = 0;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (std::size_t k = 0; k < 4; ++k) {
    const auto& p = pa.shape.vertices[k];
    const auto& q = pa.shape.vertices[(k + 1) % 4];
    area += 0.5 * (p.x() * q.y() - p.y() * q.x());
    sum += p;
  }
  EXPECT_NEAR(area, 5.0, 1e-12);  // positive: counter-clockwise
  EXPECT_LE(sum.norm(), 1e-12);
  // Same vertex set either way.
  for (const auto& v : pb.shape.vertices) {
    bool found = false;
    for (const auto& w : pa.shape.vertices) found |= (v - w).norm() < 1e-12;
    EXPECT_TRUE(found);
  }
  EXPECT_NO_THROW(validateScene(b));
}

// The first 8 lines of kValidScene2D: everything but the obstacles.
std::string headerOnly() {
  auto lines = testing::splitLines(kValidScene2D);
  lines.resize(8);
  return joinLines(lines);
}

// ---- errors, one group per class ---------------------------------------------------------------

TEST(LoaderErrors, ExactMessageFormat) {
  try {
    parseScene(replaceLine(kValidScene2D, 17,
                           "    motion: {type: bounce, velocity: [1.5, 0, 0], lower: [6, 14], "
                           "upper: [14, 14]}"),
               kFile);
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_STREQ(e.what(),
                 "scenes/x.yaml:17: obstacles[3].motion.velocity: expected 2 numbers, "
                 "got 3");
  }
}

TEST(LoaderErrors, UnreadableFile) {
  try {
    loadScene("/nonexistent/dir/x.yaml");
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_EQ(e.line(), 0);
    EXPECT_EQ(e.file(), "/nonexistent/dir/x.yaml");
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/dir/x.yaml: cannot open"));
  }
  EXPECT_THROW(loadScene("/tmp"), SceneError);  // a directory
}

TEST(LoaderErrors, ErrorsFromFilesNameTheFile) {
  const TempFile good(kValidScene2D);
  EXPECT_EQ(loadScene(good.path()).source_file, good.path());
  const TempFile bad(replaceLine(kValidScene2D, 20, "    radius: -1.0"));
  try {
    loadScene(bad.path());
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_EQ(e.file(), bad.path());
    EXPECT_EQ(std::string(e.what()).rfind(bad.path() + ":20: obstacles[4].radius: ", 0), 0u)
        << e.what();
  }
  const TempFile syntax("name: x\nstart: [1, 2\n");
  try {
    loadScene(syntax.path());
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_EQ(e.file(), syntax.path());
    EXPECT_GT(e.line(), 0);
    EXPECT_THAT(e.what(), HasSubstr("YAML syntax error"));
  }
  // Over 4 MiB: rejected before parsing.
  const TempFile huge(std::string(kValidScene2D) + "#" + std::string(4u << 20, 'x') + "\n");
  try {
    loadScene(huge.path());
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_THAT(e.what(), HasSubstr("too large"));
  }
}

TEST(LoaderErrors, SyntaxErrors) {
  try {
    parseScene(replaceLine(kValidScene2D, 4, "start: [1, 1"), kFile);
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_GE(e.line(), 4);
    EXPECT_LE(e.line(), 5);
    EXPECT_THAT(e.what(), HasSubstr("YAML syntax error"));
  }
  expectError(replaceLine(kValidScene2D, 7, "noise: {execution: 0.05, localization: 0.05}}"), 7, "",
              "YAML syntax error");
  expectError(replaceLine(kValidScene2D, 5, "goal: [19, 19]\n  bad: indentation"), 6, "",
              "YAML syntax error");
}

TEST(LoaderErrors, TopLevelMustBeOneMap) {
  expectError("- a\n- b\n", 1, "", "top level must be a map");
  expectError("just words\n", 1, "", "top level must be a map");
  expectError("", 0, "", "empty");
  expectError("# only a comment\n", 0, "", "empty");
  expectError(std::string(kValidScene2D) + "---\nname: second\n", 24, "", "single YAML document");
}

TEST(LoaderErrors, UnknownKeysListTheAllowedOnes) {
  expectError(std::string(kValidScene2D) + "colour: red\n", 24, "colour",
              "unknown key; allowed keys: name, workspace, robot, start, goal, horizon, noise, "
              "seed, obstacles");
  expectError(replaceLine(kValidScene2D, 3, "robot: {radius: 0.5, speeed: 3.0}"), 3, "robot.speeed",
              "allowed keys: radius, max_speed");
  expectError(replaceLine(kValidScene2D, 15, "    sise: [3, 1]"), 15, "obstacles[3].sise",
              "allowed keys: name, shape, motion, size, center, angle");
  expectError(replaceLine(kValidScene2D, 17,
                          "    motion: {type: bounce, velocity: [1.5, 0], lower: [6, 14], "
                          "upper: [14, 14], phase: 1}"),
              17, "obstacles[3].motion.phase", "allowed keys: type, velocity, lower, upper");
  expectError(replaceLine(kValidScene2D, 11,
                          "  - {name: disc, shape: circle, radius: 0.8, center: [5, 5], "
                          "motion: {type: static, velocity: [1, 0]}}"),
              11, "obstacles[1].motion.velocity", "allowed keys: type");
  expectError(replaceLine(kValidScene2D, 12,
                          "  - {name: tri, shape: polygon, center: [1, 1], "
                          "vertices: [[12, 2], [14, 2], [13, 4]]}"),
              12, "obstacles[2].center", "vertex centroid");
  expectError(replaceLine(kValidScene2D, 3, "robot: {radius: 0.5, radius: 0.6}"), 3, "robot.radius",
              "duplicate key");
}

TEST(LoaderErrors, MissingRequiredKeys) {
  expectError(replaceLine(kValidScene2D, 1, ""), 1, "name", "missing required key");
  expectError(replaceLine(kValidScene2D, 3, "robot: {max_speed: 3.0}"), 3, "robot.radius",
              "missing required key");
  expectError(replaceLine(kValidScene2D, 3, ""), 1, "robot", "missing required key");
  expectError(replaceLine(kValidScene2D, 6, ""), 1, "horizon", "missing required key");
  expectError(replaceLine(kValidScene2D, 6, "horizon: {duration: 10.0}"), 6, "horizon.dt",
              "missing required key");
  expectError(replaceLine(kValidScene2D, 2, "workspace: {lower: [0, 0], upper: [20, 20]}"), 2,
              "workspace.dimension", "missing required key");
  expectError(replaceLine(kValidScene2D, 16, ""), 13, "obstacles[3].center",
              "missing required key");
  expectError(replaceLine(kValidScene2D, 11, "  - {name: disc, radius: 0.8, center: [5, 5]}"), 11,
              "obstacles[1].shape", "missing required key");
  expectError(replaceLine(kValidScene2D, 22,
                          "    motion: {type: random_acceleration, max_acceleration: 0.5}"),
              22, "obstacles[4].motion.max_speed", "missing required key");
  expectError(replaceLine(kValidScene2D, 22, "    motion: {max_speed: 1.0}"), 22,
              "obstacles[4].motion.type", "missing required key");
}

TEST(LoaderErrors, WrongTypes) {
  expectError(replaceLine(kValidScene2D, 4, "start: [1, x]"), 4, "start[1]",
              "expected a number, got 'x'");
  expectError(replaceLine(kValidScene2D, 4, "start: {x: 1, y: 1}"), 4, "start",
              "expected a list of 2 numbers, got a map");
  expectError(replaceLine(kValidScene2D, 20, "    radius: \"1.0\""), 20, "obstacles[4].radius",
              "quoted string");
  expectError(replaceLine(kValidScene2D, 20, "    radius:"), 20, "obstacles[4].radius",
              "expected a number, got nothing");
  expectError(headerOnly() + "obstacles: {a: 1}\n", 9, "obstacles",
              "expected a list of obstacles, got a map");
  expectError(replaceLine(kValidScene2D, 3, "robot: [0.5, 3.0]"), 3, "robot",
              "expected a map, got a list");
  expectError(replaceLine(kValidScene2D, 1, "name: [a, b]"), 1, "name",
              "expected a word, got a list");
  expectError(replaceLine(kValidScene2D, 10, "  - wall"), 10, "obstacles[0]",
              "expected a map, got 'wall'");
  expectError(replaceLine(kValidScene2D, 12,
                          "  - {name: tri, shape: polygon, vertices: [[12, 2], 14, [13, 4]]}"),
              12, "obstacles[2].vertices[1]", "expected a list of 2 numbers, got '14'");
  expectError(replaceLine(kValidScene2D, 14, "    shape: {kind: box}"), 14, "obstacles[3].shape",
              "expected a word, got a map");
  expectError(replaceLine(kValidScene2D, 4, "start: [0x10, 1]"), 4, "start[0]",
              "expected a number");
}

TEST(LoaderErrors, VectorLengthsFollowTheDimension) {
  expectError(replaceLine(kValidScene2D, 5, "goal: [19]"), 5, "goal", "expected 2 numbers, got 1");
  expectError(
      replaceLine(kValidScene2D, 2, "workspace: {dimension: 3, lower: [0, 0], upper: [20, 20]}"), 2,
      "workspace.lower", "expected 3 numbers, got 2");
  expectError(
      replaceLine(kValidScene2D, 2, "workspace: {dimension: 4, lower: [0, 0], upper: [20, 20]}"), 2,
      "workspace.dimension", "must be 2 or 3, got 4");
  expectError(
      replaceLine(kValidScene2D, 2, "workspace: {dimension: 2.5, lower: [0, 0], upper: [20, 20]}"),
      2, "workspace.dimension", "expected a non-negative integer");
  expectError(
      replaceLine(kValidScene2D, 12,
                  "  - {name: tri, shape: polygon, vertices: [[12, 2], [14, 2, 0], [13, 4]]}"),
      12, "obstacles[2].vertices[1]", "expected 2 numbers, got 3");
  expectError(
      replaceLine(kValidScene3D, 11,
                  "  - {name: ball, shape: sphere, radius: 1.2, center: [10, 4, 3],"
                  " motion: {type: waypoints, points: [[10, 16, 5], [4, 10]], speed: 1.5}}"),
      11, "obstacles[3].motion.points[1]", "expected 3 numbers, got 2");
}

TEST(LoaderErrors, NonFiniteNumbers) {
  expectError(replaceLine(kValidScene2D, 11,
                          "  - {name: disc, shape: circle, radius: .nan, center: [5, 5]}"),
              11, "obstacles[1].radius", "non-finite number .nan");
  expectError(replaceLine(kValidScene2D, 4, "start: [.inf, 1]"), 4, "start[0]", "non-finite");
  expectError(replaceLine(kValidScene2D, 6, "horizon: {duration: 10.0, dt: -.Inf}"), 6,
              "horizon.dt", "non-finite");
  expectError(replaceLine(kValidScene2D, 6, "horizon: {duration: 1e999, dt: 0.5}"), 6,
              "horizon.duration", "out of range");
}

TEST(LoaderErrors, NonPositiveSizesAndRates) {
  expectError(
      replaceLine(kValidScene2D, 11, "  - {name: disc, shape: circle, radius: 0, center: [5, 5]}"),
      11, "obstacles[1].radius", "must be > 0, got 0");
  expectError(replaceLine(kValidScene2D, 10,
                          "  - {name: wall, shape: box, size: [8, -1], center: [10, 10]}"),
              10, "obstacles[0].size[1]", "must be > 0, got -1");
  expectError(replaceLine(kValidScene2D, 3, "robot: {radius: -0.5}"), 3, "robot.radius", "> 0");
  expectError(replaceLine(kValidScene2D, 3, "robot: {radius: 0.5, max_speed: 0}"), 3,
              "robot.max_speed", "must be in [0.001, 10000] m/s, got 0");
  // Below the planners' own lower limit: refused when the scene loads, not when a plan starts.
  expectError(replaceLine(kValidScene2D, 3, "robot: {radius: 0.5, max_speed: 1e-9}"), 3,
              "robot.max_speed", "must be in [0.001, 10000] m/s");
  expectError(replaceLine(kValidScene2D, 6, "horizon: {duration: 0, dt: 0.5}"), 6,
              "horizon.duration", "> 0");
  expectError(replaceLine(kValidScene2D, 6, "horizon: {duration: 10, dt: 0}"), 6, "horizon.dt",
              "> 0");
  expectError(replaceLine(kValidScene2D, 23,
                          "  - {name: walker, shape: circle, radius: 0.5, center: [3, 15],"
                          " motion: {type: waypoints, points: [[6, 15]], speed: 0}}"),
              23, "obstacles[5].motion.speed", "> 0");
  expectError(replaceLine(kValidScene2D, 22,
                          "    motion: {type: random_acceleration, max_acceleration: 0.5, "
                          "max_speed: 0}"),
              22, "obstacles[4].motion.max_speed", "> 0");
  expectError(
      replaceLine(kValidScene3D, 8,
                  "  - {name: pillar, shape: cylinder, radius: 1, length: 0, center: [7, 7, 4]}"),
      8, "obstacles[0].length", "> 0");
  expectError(replaceLine(kValidScene2D, 7, "noise: {execution: -0.1}"), 7, "noise.execution",
              "must be >= 0");
}

TEST(LoaderErrors, WorkspaceBoundsAndStartGoal) {
  expectError(
      replaceLine(kValidScene2D, 2, "workspace: {dimension: 2, lower: [0, 0], upper: [20, 0]}"), 2,
      "workspace.upper", "must exceed lower");
  expectError(replaceLine(kValidScene2D, 4, "start: [-1, 1]"), 4, "start",
              "start (-1, 1) is outside the workspace (0, 0) .. (20, 20)");
  expectError(replaceLine(kValidScene2D, 5, "goal: [19, 21]"), 5, "goal", "outside the workspace");
}

TEST(LoaderErrors, NamesAndDuplicates) {
  expectError(replaceLine(kValidScene2D, 1, "name: bad name!"), 1, "name",
              "must match [A-Za-z0-9_-]+");
  expectError(replaceLine(kValidScene2D, 11,
                          "  - {name: \"a.b\", shape: circle, radius: 0.8, center: [5, 5]}"),
              11, "obstacles[1].name", "must match");
  expectError(replaceLine(kValidScene2D, 11,
                          "  - {name: wall, shape: circle, radius: 0.8, center: [5, 5]}"),
              11, "obstacles[1].name", "duplicate obstacle name 'wall' (also obstacles[0])");
}

TEST(LoaderErrors, ShapesMustFitTheDimension) {
  expectError(replaceLine(kValidScene2D, 11,
                          "  - {name: disc, shape: sphere, radius: 0.8, center: [5, 5]}"),
              11, "obstacles[1].shape", "only valid in 3D scenes");
  expectError(replaceLine(kValidScene2D, 11, "  - {name: disc, shape: triangle}"), 11,
              "obstacles[1].shape", "unknown shape 'triangle'; 2D shapes: circle, box, polygon");
  expectError(replaceLine(kValidScene3D, 11,
                          "  - {name: ball, shape: circle, radius: 1.2, center: [10, 4, 3]}"),
              11, "obstacles[3].shape", "only valid in 2D scenes");
  expectError(
      replaceLine(
          kValidScene3D, 9,
          "  - {name: beam, shape: box, size: [10, 1, 1], center: [10, 10, 3], angle: 0.3}"),
      9, "obstacles[1].angle", "3D shapes use rpy");
  expectError(
      replaceLine(kValidScene2D, 10,
                  "  - {name: wall, shape: box, size: [8, 1], center: [10, 10], rpy: [0, 0, 1]}"),
      10, "obstacles[0].rpy", "a 2D box takes angle");
  expectError(replaceLine(kValidScene2D, 11,
                          "  - {name: disc, shape: circle, radius: 0.8, center: [5, 5], angle: 1}"),
              11, "obstacles[1].angle", "unknown key");
}

std::string polygonScene(const std::string& vertices) {
  return replaceLine(kValidScene2D, 12,
                     "  - {name: tri, shape: polygon, vertices: " + vertices + "}");
}

TEST(LoaderErrors, InvalidPolygons) {
  const std::string f = "obstacles[2].vertices";
  expectError(polygonScene("[[0, 0], [1, 0]]"), 12, f, "at least 3 vertices, got 2");
  expectError(polygonScene("[[0, 0], [4, 0], [4, 4], [2, 1], [0, 4]]"), 12, f, "not convex");
  expectError(polygonScene("[[0, 0], [4, 4], [4, 1], [0, 4]]"), 12, f, "not convex");  // bow-tie
  // A pentagram turns the same way at every vertex but winds twice.
  std::string star = "[";
  for (int k = 0; k < 5; ++k) {
    const double a = M_PI / 2 + k * 4 * M_PI / 5;
    star += (k ? ", [" : "[") + std::to_string(5 + 3 * std::cos(a)) + ", " +
            std::to_string(5 + 3 * std::sin(a)) + "]";
  }
  expectError(polygonScene(star + "]"), 12, f, "self-intersecting");
  expectError(polygonScene("[[0, 0], [1, 0], [2, 0], [1, 1]]"), 12, f, "collinear");
  expectError(polygonScene("[[0, 0], [1, 0], [1, 0], [0, 1]]"), 12, f, "repeated vertex");
  expectError(polygonScene("[[0, 0], [1e-7, 0], [0, 1e-7]]"), 12, f, "zero area");
  expectError(polygonScene("[[0, 0], [1, 0], [.nan, 1]]"), 12, f + "[2][0]", "non-finite");
}

TEST(LoaderErrors, HorizonMustDivide) {
  expectError(replaceLine(kValidScene2D, 6, "horizon: {duration: 10.0, dt: 0.3}"), 6, "horizon.dt",
              "must divide duration");
  expectError(replaceLine(kValidScene2D, 6, "horizon: {duration: 10.0, dt: 20}"), 6, "horizon.dt",
              "must divide duration");
  // 0.3 / 0.1 is not exactly 3 in binary, but within the tolerance.
  EXPECT_EQ(parseScene(replaceLine(kValidScene2D, 6, "horizon: {duration: 0.3, dt: 0.1}"))
                .horizon.layers(),
            3);
}

std::string guardMotion(const std::string& motion) {
  return replaceLine(kValidScene2D, 17, "    motion: " + motion);
}

TEST(LoaderErrors, MotionRules) {
  const std::string m = "obstacles[3].motion";
  expectError(guardMotion("{type: bounce, velocity: [1.5, 0], lower: [6, 14], upper: [4, 14]}"), 17,
              m + ".upper", "must be >= lower");
  expectError(guardMotion("{type: bounce, velocity: [1.5, 0], lower: [11, 14], upper: [14, 14]}"),
              17, m + ".lower", "center must lie within [lower, upper]");
  expectError(guardMotion("{type: bounce, velocity: [1.5, 1], lower: [6, 14], upper: [14, 14]}"),
              17, m + ".velocity", "component 1 is nonzero but lower == upper");
  expectError(guardMotion("{type: random_acceleration, max_acceleration: -1, max_speed: 1}"), 17,
              m + ".max_acceleration", "must be >= 0");
  expectError(guardMotion("{type: random_acceleration, initial_velocity: [3, 0], "
                          "max_acceleration: 1, max_speed: 1}"),
              17, m + ".initial_velocity", "speed 3 exceeds max_speed 1");
  expectError(replaceLine(kValidScene2D, 21, "    center: [25, 8]"), 22, "obstacles[4].motion",
              "center (25, 8) is outside the workspace");
  expectError(guardMotion("{type: waypoints, points: [], speed: 1}"), 17, m + ".points",
              "at least 1 point");
  expectError(guardMotion("{type: waypoints, points: [[1, 1]], speed: -2}"), 17, m + ".speed",
              "must be > 0");
  expectError(guardMotion("{type: teleport}"), 17, m + ".type",
              "unknown motion type 'teleport'; allowed: static, bounce, random_acceleration, "
              "waypoints");
  EXPECT_EQ(parseScene(guardMotion("{type: static}")).obstacles[3].motion.kind, MotionKind::Static);
}

TEST(LoaderErrors, SeedMustBeANonNegativeInteger) {
  expectError(replaceLine(kValidScene2D, 8, "seed: -1"), 8, "seed", "non-negative integer");
  expectError(replaceLine(kValidScene2D, 8, "seed: 1.5"), 8, "seed", "non-negative integer");
  expectError(replaceLine(kValidScene2D, 8, "seed: abc"), 8, "seed", "non-negative integer");
  expectError(replaceLine(kValidScene2D, 8, "seed: 18446744073709551616"), 8, "seed",
              "out of range");
  EXPECT_EQ(parseScene(replaceLine(kValidScene2D, 8, "seed: 18446744073709551615")).seed,
            18446744073709551615ull);
}

TEST(LoaderErrors, AbsurdCountsAndNesting) {
  std::string many = "obstacles: [";
  for (int i = 0; i <= 100000; ++i) many += "{},";
  many += "]";
  expectError(headerOnly() + many + "\n", 9, "obstacles", "too many entries (100001");
  expectError(replaceLine(kValidScene2D, 4, "start: " + std::string(100, '[')), 4, "",
              "nesting deeper than 64 levels");
}

TEST(ValidateScene, ChecksScenesBuiltInCode) {
  Scene s = parseScene(kValidScene2D);
  EXPECT_NO_THROW(validateScene(s));
  s.obstacles[1].shape.radius = -2;
  s.obstacles[1].line = 42;
  try {
    validateScene(s);
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_EQ(e.file(), "<scene>");
    EXPECT_EQ(e.line(), 42);
    EXPECT_EQ(e.field(), "obstacles[1].radius");
  }
  s = parseScene(kValidScene2D);
  s.horizon.dt = 0.3;
  s.source_file = "built.yaml";
  try {
    validateScene(s);
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()),
              "built.yaml: horizon.dt: must divide duration (10 / 0.3 = "
              "33.333333333333336 is not a whole number of layers)");
  }
  s = parseScene(kValidScene2D);
  s.start.z() = 1.0;  // 2D scenes keep z = 0
  EXPECT_THROW(validateScene(s), SceneError);
  s = parseScene(kValidScene2D);
  std::swap(s.obstacles[2].shape.vertices[0], s.obstacles[2].shape.vertices[1]);  // now clockwise
  EXPECT_THROW(validateScene(s), SceneError);
  s = parseScene(kValidScene2D);
  s.obstacles[0].rotation = Eigen::AngleAxisd(0.3, Vec3::UnitX()).toRotationMatrix();
  EXPECT_THROW(validateScene(s), SceneError);
  s = parseScene(kValidScene2D);
  s.obstacles[0].shape.kind = ShapeKind::Sphere;
  EXPECT_THROW(validateScene(s), SceneError);
}

}  // namespace
}  // namespace posh::scene
