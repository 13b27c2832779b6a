// Scene data model: spellings, derived quantities and the one-line summary.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "posh/scene/Scene.h"
#include "posh/scene/SceneLoader.h"
#include "scene/scene_test_data.h"

namespace posh::scene {
namespace {

TEST(SceneModel, ShapeAndMotionSpellingsMatchTheYamlFormat) {
  EXPECT_STREQ(toString(ShapeKind::Circle), "circle");
  EXPECT_STREQ(toString(ShapeKind::Box2D), "box");
  EXPECT_STREQ(toString(ShapeKind::Polygon), "polygon");
  EXPECT_STREQ(toString(ShapeKind::Sphere), "sphere");
  EXPECT_STREQ(toString(ShapeKind::Box3D), "box");
  EXPECT_STREQ(toString(ShapeKind::Cylinder), "cylinder");
  EXPECT_STREQ(toString(ShapeKind::Capsule), "capsule");
  EXPECT_STREQ(toString(MotionKind::Static), "static");
  EXPECT_STREQ(toString(MotionKind::Bounce), "bounce");
  EXPECT_STREQ(toString(MotionKind::RandomAcceleration), "random_acceleration");
  EXPECT_STREQ(toString(MotionKind::Waypoints), "waypoints");
}

TEST(SceneModel, BoundingRadiusEnclosesEachShape) {
  Shape s;
  s.kind = ShapeKind::Circle;
  s.radius = 2.0;
  EXPECT_DOUBLE_EQ(s.boundingRadius(), 2.0);
  s.kind = ShapeKind::Box2D;
  s.size = Vec3(6, 8, 0);
  EXPECT_DOUBLE_EQ(s.boundingRadius(), 5.0);
  s.kind = ShapeKind::Box3D;
  s.size = Vec3(2, 3, 6);
  EXPECT_DOUBLE_EQ(s.boundingRadius(), 3.5);
  s.kind = ShapeKind::Cylinder;
  s.radius = 3.0;
  s.length = 8.0;
  EXPECT_DOUBLE_EQ(s.boundingRadius(), 5.0);
  s.kind = ShapeKind::Capsule;
  EXPECT_DOUBLE_EQ(s.boundingRadius(), 7.0);
  s.kind = ShapeKind::Polygon;
  s.vertices = {{1, 0}, {0, 2}, {-1, -1}};
  EXPECT_DOUBLE_EQ(s.boundingRadius(), 2.0);
}

TEST(SceneModel, WorkspaceContainsIsInclusiveAndIgnoresUnusedAxes) {
  Workspace w;
  w.dimension = 2;
  w.lower = Vec3(0, 0, 0);
  w.upper = Vec3(10, 5, 0);
  EXPECT_TRUE(w.contains(Vec3(0, 5, 99)));  // z is not a workspace axis in 2D
  EXPECT_TRUE(w.contains(Vec3(10, 0, 0)));
  EXPECT_FALSE(w.contains(Vec3(10.001, 0, 0)));
  EXPECT_FALSE(w.contains(Vec3(1, -1e-9, 0)));
  EXPECT_FALSE(w.contains(Vec3(std::nan(""), 1, 0)));
  w.dimension = 3;
  w.upper.z() = 1.0;
  EXPECT_TRUE(w.contains(Vec3(1, 1, 1)));
  EXPECT_FALSE(w.contains(Vec3(1, 1, 1.5)));
}

TEST(SceneModel, HorizonLayersRoundsTheRatio) {
  Horizon h;
  h.duration = 15.0;
  h.dt = 0.5;
  EXPECT_EQ(h.layers(), 30);
  h.duration = 0.3;
  h.dt = 0.1;  // 2.9999999999999996 in binary
  EXPECT_EQ(h.layers(), 3);
  h.dt = 0.0;
  EXPECT_EQ(h.layers(), 0);
}

TEST(SceneModel, DescribeSummarisesTheScene) {
  const Scene s = parseScene(testing::kValidScene2D);
  EXPECT_EQ(s.movingObstacleCount(), 3u);
  EXPECT_EQ(describe(s),
            "test_scene: 2D, 6 obstacles (3 static, 3 moving), 20 layers, dt 0.5 s, "
            "start (1, 1) goal (19, 19)");
  const Scene s3 = parseScene(testing::kValidScene3D);
  EXPECT_EQ(describe(s3),
            "hall_3d: 3D, 5 obstacles (3 static, 2 moving), 24 layers, dt 0.5 s, "
            "start (2, 2, 2) goal (18, 18, 4)");
}

TEST(SceneModel, RepositoryScenesLoad) {
  // Every scene shipped in scenes/ loads, validates and round-trips through toYaml.
  int count = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(POSH_SOURCE_DIR) + "/scenes")) {
    if (entry.path().extension() != ".yaml") continue;
    const std::string path = entry.path().string();
    Scene s;
    ASSERT_NO_THROW(s = loadScene(path)) << path;
    EXPECT_EQ(s.source_file, path);
    EXPECT_NO_THROW(validateScene(s));
    EXPECT_EQ(describe(s).rfind(s.name + ": " + std::to_string(s.dimension()) + "D, ", 0), 0u);
    // Named with its path, so that a map reference resolves from the scene's folder.
    EXPECT_NO_THROW(parseScene(toYaml(s), path)) << path;
    ++count;
  }
  EXPECT_GE(count, 3);
}

}  // namespace
}  // namespace posh::scene
