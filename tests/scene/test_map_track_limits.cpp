// Occupancy maps and recorded tracks are held to the scene's numeric range (SceneLimits.h) at
// load time, with errors naming the file, the line and the field, like every other field.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "maps/map_test_util.h"
#include "posh/scene/OccupancyMap.h"
#include "posh/scene/SceneLimits.h"
#include "posh/scene/SceneLoader.h"

namespace posh::scene {
namespace {

using maps_test::pgmFromRows;
using maps_test::ScratchDir;

const std::vector<std::string> kRoom = {
    "##########",  //
    "#........#",  //
    "#........#",  //
    "##########",
};

std::string mapScene(const std::string& map_entry) {
  return "name: mapped\n"
         "workspace: {dimension: 2, lower: [0, 0], upper: [10, 4]}\n"
         "robot: {radius: 0.2, max_speed: 1.0}\n"
         "start: [1, 1.5]\n"
         "goal: [9, 1.5]\n"
         "horizon: {duration: 10, dt: 0.5}\n"
         "map: " +
         map_entry + "\nobstacles: []\n";
}

// loadScene of a scene naming room.yaml (written from `map_yaml`, image room.pgm, 10 x 4 cells)
// must fail in `file` at `line` on `field` with `words` in the message.
void expectMapError(const std::string& map_yaml, const std::string& file, int line,
                    const std::string& field, const std::string& words,
                    const std::string& pgm = pgmFromRows(kRoom)) {
  SCOPED_TRACE(map_yaml);
  ScratchDir dir("limits");
  dir.write("room.pgm", pgm);
  dir.write("room.yaml", map_yaml);
  const std::string scene = dir.write("scene.yaml", mapScene("room.yaml"));
  try {
    loadScene(scene);
    ADD_FAILURE() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.file(), dir.file(file)) << e.what();
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.field(), field) << e.what();
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

TEST(MapLimits, ResolutionIsWithinTheRange) {
  ScratchDir dir("ok");
  dir.write("room.pgm", pgmFromRows(kRoom));
  dir.write("room.yaml", "image: room.pgm\nresolution: 1\norigin: [0, 0, 0]\n");
  EXPECT_NO_THROW(loadScene(dir.write("scene.yaml", mapScene("room.yaml"))));

  expectMapError("image: room.pgm\nresolution: 1e-5\norigin: [0, 0, 0]\n", "room.yaml", 2,
                 "resolution", "must be in [1e-4, 1e6] m per cell, got 1e-5");
  expectMapError("image: room.pgm\nresolution: 1e7\norigin: [0, 0, 0]\n", "room.yaml", 2,
                 "resolution", "must be in [1e-4, 1e6] m per cell, got 1e7");
}

TEST(MapLimits, TheWholeMapLiesWithinTheCoordinateRange) {
  // 10 cells of 2e5 m reach x = 2e6: the origin is fine, the far corners are not.
  expectMapError("image: room.pgm\nresolution: 2e5\norigin: [0, 0, 0]\n", "room.yaml", 2,
                 "resolution",
                 "10 x 4 cells of 2e5 m from the origin (line 3) reach (2e6, 0), outside "
                 "the scene range [-1e6, 1e6] m");
  // Turned by 90 degrees, the image's width runs along y.
  expectMapError("image: room.pgm\nresolution: 2e5\norigin: [0, 0, 1.5707963267948966]\n",
                 "room.yaml", 2, "resolution", "outside the scene range");
  // The origin is checked against the range before the workspace.
  expectMapError("image: room.pgm\nresolution: 1\norigin: [-1e300, 0, 0]\n", "room.yaml", 3,
                 "origin", "component 0 is outside the scene range [-1e6, 1e6] m, got -1e300");
}

TEST(MapLimits, AMapFileOnItsOwnIsHeldToTheRangeToo) {
  // loadMapFile (posh scene import-tracks --map) has no workspace to compare the origin with.
  ScratchDir dir("alone");
  dir.write("room.pgm", pgmFromRows(kRoom));
  const std::string yaml =
      dir.write("room.yaml", "image: room.pgm\nresolution: 1\norigin: [0, 2e6, 0]\n");
  try {
    loadMapFile(yaml);
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.file(), yaml);
    EXPECT_EQ(e.line(), 3);
    EXPECT_EQ(e.field(), "origin");
    EXPECT_NE(std::string(e.what()).find("component 1 is outside the scene range"),
              std::string::npos)
        << e.what();
  }
}

TEST(MapLimits, CellCountsAreTheSceneLimits) {
  EXPECT_EQ(kMaxMapSide, limits::kMaxMapSide);
  EXPECT_EQ(kMaxMapCells, limits::kMaxMapCells);
  // 3000 x 3000 cells: each side within 32768, the count over 2^22.
  expectMapError("image: room.pgm\nresolution: 1\norigin: [0, 0, 0]\n", "room.pgm", 2, "width",
                 "9000000 pixels is over the limit of 4194304", "P5\n3000 3000\n255\n");
}

// A scene with one track obstacle; `times` and `points` are YAML flow lists, each on its line
// (14 and 15).
std::string trackScene(const std::string& times, const std::string& points) {
  return "name: tracked\n"
         "workspace: {dimension: 2, lower: [0, 0], upper: [10, 10]}\n"
         "robot: {radius: 0.2, max_speed: 1.0}\n"
         "start: [1, 1]\n"
         "goal: [9, 9]\n"
         "horizon: {duration: 10, dt: 0.5}\n"
         "obstacles:\n"
         "  - name: person\n"
         "    shape: circle\n"
         "    radius: 0.3\n"
         "    center: [5, 5]\n"
         "    motion:\n"
         "      type: track\n"
         "      times: " +
         times +
         "\n"
         "      points:\n"
         "        - " +
         points + "\n";
}

void expectTrackError(const std::string& times, const std::string& points, int line,
                      const std::string& field, const std::string& words) {
  SCOPED_TRACE(times + " / " + points);
  try {
    parseScene(trackScene(times, points), "track.yaml");
    ADD_FAILURE() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.file(), "track.yaml") << e.what();
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.field(), field) << e.what();
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

TEST(TrackLimits, PointsTimesAndSpeedsAreWithinTheRange) {
  EXPECT_NO_THROW(parseScene(trackScene("[0, 1, 2]", "[5, 5]\n        - [6, 5]\n        - [6, 6]"),
                             "track.yaml"));
  expectTrackError("[0, 1000]", "[5, 5]\n        - [2e6, 5]", 17, "obstacles[0].motion.points[1]",
                   "component 0 is outside the scene range [-1e6, 1e6] m, got 2e6");
  expectTrackError("[0, 2e6]", "[5, 5]\n        - [6, 5]", 14, "obstacles[0].motion.times[1]",
                   "must be in [-1e6, 1e6] s, got 2e6");
  expectTrackError("[-1e300, 0]", "[5, 5]\n        - [6, 5]", 14, "obstacles[0].motion.times[0]",
                   "must be in [-1e6, 1e6] s, got -1e300");
  // 4 m in a microsecond: 4e6 m/s.
  expectTrackError("[0, 1e-6]", "[5, 5]\n        - [9, 5]", 17, "obstacles[0].motion.points[1]",
                   "speed 4e6 m/s from points[0] exceeds the scene limit 10000 m/s");
}

}  // namespace
}  // namespace posh::scene
