// Occupancy maps: PGM reading and its limits, the map_server YAML keys, the distance field
// against brute force over the cells, its gradient against finite differences, and the map as
// static geometry under the primitive obstacles in SceneDistance.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "maps/map_test_util.h"
#include "posh/scene/DynamicScene.h"
#include "posh/scene/OccupancyMap.h"
#include "posh/scene/SceneDistance.h"
#include "posh/scene/SceneLoader.h"

namespace posh::scene {
namespace {

using maps_test::pgmFromRows;
using maps_test::ScratchDir;

// Expects parsePgm(bytes) to fail on `field` with a message containing `words`.
void expectPgmError(const std::string& bytes, const std::string& field, const std::string& words,
                    std::size_t max_cells = kMaxMapCells) {
  SCOPED_TRACE(field + " / " + words);
  try {
    parsePgm(bytes, "m.pgm", max_cells);
    ADD_FAILURE() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.file(), "m.pgm");
    EXPECT_EQ(e.field(), field) << e.what();
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

TEST(Pgm, ReadsBinaryAndAsciiAlike) {
  const std::string p5 = std::string("P5\n# a comment\n3 2\n255\n") + '\x00' + '\x80' + '\xff' +
                         '\x01' + '\x02' + '\x03';
  const std::string p2 = "P2\n3 2\n255\n0 128 255\n# comment in the raster\n1 2 3\n";
  for (const std::string& bytes : {p5, p2}) {
    const PgmImage img = parsePgm(bytes, "m.pgm");
    ASSERT_EQ(img.width, 3);
    ASSERT_EQ(img.height, 2);
    EXPECT_EQ(img.pixels, (std::vector<std::uint16_t>{0, 128, 255, 1, 2, 3}));
  }
  // 16-bit binary: big-endian.
  const std::string p16 = std::string("P5 1 1 65535\n") + '\x12' + '\x34';
  EXPECT_EQ(parsePgm(p16, "m.pgm").pixels[0], 0x1234);
}

TEST(Pgm, BadInputIsAnErrorNamingTheField) {
  expectPgmError("P6\n1 1\n255\n\x01", "magic", "not a PGM");
  expectPgmError("P5\n2", "height", "truncated header");
  expectPgmError("P5\n2 x\n255\n", "height", "non-negative integer");
  expectPgmError("P5\n0 3\n255\n", "width", "at least 1");
  expectPgmError("P5\n2 2\n0\n", "maxval", "[1, 65535]");
  // Truncated: the header promises 4 x 4 pixels, 3 bytes follow.
  expectPgmError("P5\n4 4\n255\n\x01\x02\x03", "pixels", "truncated");
  // A header smaller than the data lies as much.
  expectPgmError("P5\n1 1\n255\n\x01\x02\x03", "pixels", "does not match");
  // Huge header on a tiny file: rejected before anything is allocated.
  expectPgmError("P5\n30000 30000\n255\n\x01", "width", "over the limit");
  expectPgmError("P5\n100 100\n255\n", "width", "over the limit", 1000);
  expectPgmError("P5\n999999 1\n255\n", "width", "side over the limit");
  expectPgmError("P2\n2 2\n255\n1 2 3\n", "pixels", "truncated");
  expectPgmError("P2\n2 1\n9\n1 12\n", "pixels", "above maxval");
  expectPgmError("P2\n1 1\n255\n1 2\n", "pixels", "more values");
  expectPgmError("P2\n2 1\n255\n1 -2\n", "pixels", "non-negative integer");
}

TEST(Pgm, AsciiErrorsNameTheirLine) {
  try {
    parsePgm("P2\n2 2\n255\n1 2\n3 x\n", "m.pgm");
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_EQ(e.line(), 5) << e.what();
  }
}

TEST(Pgm, FileErrors) {
  ScratchDir dir("pgm");
  EXPECT_THROW(readPgm(dir.file("missing.pgm")), SceneError);
  const std::string big = dir.write("big.pgm", std::string(2000, 'x'));
  try {
    readPgm(big, 1000);
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("over the limit of 1000 bytes"), std::string::npos);
  }
  EXPECT_THROW(readPgm(dir.file("")), SceneError);  // a directory
}

// Random occupancy, some unknown cells.
std::shared_ptr<const OccupancyMap> randomMap(int w, int h, unsigned seed, bool unknown_occupied,
                                              double yaw = 0.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<OccupancyMap::Cell> cells(static_cast<std::size_t>(w) * h);
  for (auto& c : cells) {
    const double x = u(rng);
    c = x < 0.12 ? OccupancyMap::Cell::Occupied
                 : (x < 0.16 ? OccupancyMap::Cell::Unknown : OccupancyMap::Cell::Free);
  }
  MapSpec spec;
  spec.resolution = 0.1;
  spec.origin = Eigen::Vector3d(-1.0, 2.0, yaw);
  spec.unknown_is_occupied = unknown_occupied;
  return std::make_shared<const OccupancyMap>(w, h, std::move(cells), spec);
}

TEST(OccupancyMapField, MatchesBruteForceOverTheCells) {
  for (const bool unknown_occupied : {true, false}) {
    const auto map = randomMap(23, 17, 5, unknown_occupied);
    const double r = map->resolution();
    // The field includes a one-cell border of unknown cells around the image.
    auto blocked = [&](int i, int j) {
      if (i < 0 || j < 0 || i >= map->width() || j >= map->height()) return unknown_occupied;
      return map->blocked(i, j);
    };
    for (int j = 0; j < map->height(); ++j) {
      for (int i = 0; i < map->width(); ++i) {
        const bool self = blocked(i, j);
        double best = std::numeric_limits<double>::infinity();
        for (int b = -1; b <= map->height(); ++b)
          for (int a = -1; a <= map->width(); ++a)
            if (blocked(a, b) != self) best = std::min(best, std::hypot(a - i, b - j));
        const double expected = (self ? -1.0 : 1.0) * r * (best - 0.5);
        ASSERT_NEAR(map->centerDistance(i, j), expected, 1e-12) << i << ", " << j;
        // At a cell centre the interpolant is the centre value.
        ASSERT_NEAR(map->signedDistance(map->cellCenter(i, j)), expected, 1e-9);
      }
    }
  }
}

TEST(OccupancyMapField, GradientMatchesFiniteDifferences) {
  for (const double yaw : {0.0, 0.4}) {
    const auto map = randomMap(30, 20, 11, true, yaw);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(0.05, 0.95);
    const double r = map->resolution();
    for (int n = 0; n < 400; ++n) {
      // Inside a cell of the interpolation grid (away from its lines, where it has kinks).
      const int i = static_cast<int>(u(rng) * (map->width() - 1));
      const int j = static_cast<int>(u(rng) * (map->height() - 1));
      const Eigen::Vector2d local((i + 0.5 + u(rng)) * r, (j + 0.5 + u(rng)) * r);
      const Eigen::Rotation2Dd R(yaw);
      const Eigen::Vector2d p = map->spec().origin.head<2>() + R * local;
      Eigen::Vector2d g;
      map->signedDistance(p, &g);
      const double h = 1e-7;
      for (int a = 0; a < 2; ++a) {
        Eigen::Vector2d e = Eigen::Vector2d::Zero();
        e[a] = h;
        const double fd = (map->signedDistance(p + e) - map->signedDistance(p - e)) / (2 * h);
        ASSERT_NEAR(g[a], fd, 1e-5) << "axis " << a << " at " << p.transpose();
      }
    }
  }
}

TEST(OccupancyMapField, FarAndNonFinitePointsAreSafe) {
  const auto map = randomMap(10, 10, 2, true);
  Eigen::Vector2d g;
  for (const double x : {-1e300, 1e300, std::numeric_limits<double>::quiet_NaN(),
                         std::numeric_limits<double>::infinity()}) {
    const double d = map->signedDistance(Eigen::Vector2d(x, x), &g);
    EXPECT_FALSE(d > 1e6);
  }
}

TEST(OccupancyMapField, ThresholdsAndNegate) {
  PgmImage img;
  img.width = 3;
  img.height = 1;
  img.maxval = 255;
  img.pixels = {0, 205, 254};
  MapSpec spec;
  auto map = OccupancyMap::fromImage(img, spec);
  EXPECT_EQ(map->cell(0, 0), OccupancyMap::Cell::Occupied);
  EXPECT_EQ(map->cell(1, 0), OccupancyMap::Cell::Unknown);
  EXPECT_EQ(map->cell(2, 0), OccupancyMap::Cell::Free);
  spec.negate = true;
  map = OccupancyMap::fromImage(img, spec);
  EXPECT_EQ(map->cell(0, 0), OccupancyMap::Cell::Free);
  EXPECT_EQ(map->cell(2, 0), OccupancyMap::Cell::Occupied);
}

// ---- the map in a scene ---------------------------------------------------------------------

const std::vector<std::string> kRooms = {
    "####################",  // top row of the image = highest y
    "#........#.........#",  //
    "#........#.........#",  //
    "#..................#",  //
    "#........#.........#",  //
    "#........#....??...#",  //
    "####################",
};

std::string sceneText(const std::string& map_entry, const std::string& obstacles = "[]") {
  return "name: mapped\n"
         "workspace: {dimension: 2, lower: [0, 0], upper: [10, 3.5]}\n"
         "robot: {radius: 0.2, max_speed: 1.0}\n"
         "start: [1, 1]\n"
         "goal: [9, 1]\n"
         "horizon: {duration: 10, dt: 0.5}\n"
         "map: " +
         map_entry +
         "\n"
         "obstacles: " +
         obstacles + "\n";
}

struct MapFiles {
  ScratchDir dir{"scene"};
  std::string scene;
  explicit MapFiles(const std::string& yaml, const std::string& map_entry = "rooms.yaml") {
    dir.write("rooms.pgm", pgmFromRows(kRooms));
    dir.write("rooms.yaml", yaml);
    scene = dir.write("scene.yaml", sceneText(map_entry));
  }
};

const char* kRoomsYaml =
    "image: rooms.pgm\nresolution: 0.5\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
    "occupied_thresh: 0.65\nfree_thresh: 0.196\n";

TEST(MapScene, LoadsRelativeToTheSceneAndRoundTrips) {
  MapFiles f(kRoomsYaml);
  const Scene s = loadScene(f.scene);
  ASSERT_TRUE(s.map);
  EXPECT_EQ(s.map->width(), 20);
  EXPECT_EQ(s.map->height(), 7);
  EXPECT_TRUE(s.map->blocked(0, 0));
  EXPECT_FALSE(s.map->blocked(1, 1));
  EXPECT_TRUE(s.map->blocked(9, 5));                           // the inner wall, image row 1
  EXPECT_EQ(s.map->cell(14, 1), OccupancyMap::Cell::Unknown);  // image row 5
  // toYaml names the same file; reading it back from the same folder gives the same map.
  const std::string again = f.dir.write("again.yaml", toYaml(s));
  const Scene t = loadScene(again);
  ASSERT_TRUE(t.map);
  EXPECT_EQ(t.map->spec().image_path, s.map->spec().image_path);
  // unknown: free from the scene.
  const std::string free_scene =
      f.dir.write("free.yaml", sceneText("{file: rooms.yaml, unknown: free}"));
  EXPECT_FALSE(loadScene(free_scene).map->blocked(14, 1));
  // Inline keys, image relative to the scene.
  const std::string inline_scene = f.dir.write(
      "inline.yaml", sceneText("{image: rooms.pgm, resolution: 0.5, origin: [0, 0, 0]}"));
  EXPECT_EQ(loadScene(inline_scene).map->width(), 20);
}

TEST(MapScene, DistanceIsTheMapUnderTheObstacles) {
  MapFiles f(kRoomsYaml);
  Scene s = loadScene(f.scene);
  auto shared = std::make_shared<const Scene>(s);
  const DynamicScene dyn(shared);
  const SceneDistance dist(dyn);
  // Room centre (2.25, 1.25): the nearest wall is the bottom wall's top edge at y = 0.5, or the
  // left wall's right edge at x = 0.5; half-cell offset puts the zero level on the cell edges.
  const Eigen::Vector3d p(2.25, 1.25, 0.0);
  ObstacleDistance nearest;
  const double d = dist.minDistance(p, 0.0, &nearest);
  EXPECT_NEAR(d, 0.75, 1e-9);
  EXPECT_EQ(nearest.obstacle, 0u);  // no primitive obstacles: the map is index 0
  std::vector<ObstacleDistance> out;
  dist.distances(p, 1.0, 0.0, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].distance, d, 1e-12);
  dist.distances(p, 0.5, 0.0, out);
  EXPECT_TRUE(out.empty());
  // Inside the wall: negative.
  EXPECT_LT(dist.minDistance(Eigen::Vector3d(0.25, 1.25, 0), 0.0), 0.0);
  // A circle on top: it comes first (index 0), the map after it.
  s.obstacles.push_back({});
  s.obstacles.back().name = "post";
  s.obstacles.back().shape.radius = 0.2;
  s.obstacles.back().center = Vec3(2.25, 1.75, 0);
  auto with_post = std::make_shared<const Scene>(s);
  const DynamicScene dyn2(with_post);
  const SceneDistance dist2(dyn2);
  EXPECT_NEAR(dist2.minDistance(p, 0.0, &nearest), 0.3, 1e-12);
  EXPECT_EQ(nearest.obstacle, 0u);
  dist2.distances(p, 1.0, 0.0, out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].obstacle, 0u);
  EXPECT_EQ(out[1].obstacle, 1u);
  EXPECT_NEAR(out[1].distance, 0.75, 1e-9);
}

// Expects loadScene(scene) to fail in `file` (a suffix) at `line` on `field`.
void expectMapError(const std::string& yaml, const std::string& file, int line,
                    const std::string& field, const std::string& words,
                    const std::string& pgm = pgmFromRows(kRooms)) {
  SCOPED_TRACE(field + " / " + words);
  MapFiles f(yaml);
  f.dir.write("rooms.pgm", pgm);
  try {
    loadScene(f.scene);
    ADD_FAILURE() << "no error";
  } catch (const SceneError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.file(), f.dir.file(file)) << what;
    EXPECT_EQ(e.line(), line) << what;
    EXPECT_EQ(e.field(), field) << what;
    EXPECT_NE(what.find(words), std::string::npos) << what;
  }
}

TEST(MapScene, BadMapsAreErrorsNamingFileLineAndField) {
  expectMapError("image: rooms.pgm\nresolution: 0\norigin: [0, 0, 0]\n", "rooms.yaml", 2,
                 "resolution", "must be > 0");
  expectMapError("image: rooms.pgm\nresolution: -0.1\norigin: [0, 0, 0]\n", "rooms.yaml", 2,
                 "resolution", "must be > 0");
  expectMapError("image: rooms.pgm\nresolution: nan\norigin: [0, 0, 0]\n", "rooms.yaml", 2,
                 "resolution", "finite");
  expectMapError("image: rooms.pgm\nresolution: .nan\norigin: [0, 0, 0]\n", "rooms.yaml", 2,
                 "resolution", "expected a number");
  expectMapError("image: rooms.pgm\nresolution: 0.5\norigin: [-5, 0, 0]\n", "rooms.yaml", 3,
                 "origin", "outside the workspace");
  expectMapError("image: nothere.pgm\nresolution: 0.5\norigin: [0, 0, 0]\n", "rooms.yaml", 1,
                 "image", "cannot open");
  expectMapError("image: rooms.pgm\nresolution: 0.5\n", "rooms.yaml", 1, "origin",
                 "missing required key");
  expectMapError("image: rooms.pgm\nresolution: 0.5\norigin: [0, 0, 0]\nmode: scale\n",
                 "rooms.yaml", 4, "mode", "trinary");
  expectMapError("image: rooms.pgm\nresolution: 0.5\norigin: [0, 0, 0]\nfree_thresh: 0.9\n",
                 "rooms.yaml", 4, "free_thresh", "occupied_thresh");
  expectMapError("image: rooms.pgm\nresolution: 0.5\norigin: [0, 0, 0]\ncolour: red\n",
                 "rooms.yaml", 4, "colour", "unknown key");
  // The image itself: truncated, and a header that lies.
  expectMapError(kRoomsYaml, "rooms.pgm", 0, "pixels", "truncated", "P5\n20 7\n255\n\x01\x02");
  expectMapError(kRoomsYaml, "rooms.pgm", 2, "width", "over the limit", "P5\n5000 5000\n255\n");
  // The map file itself missing: named by the scene.
  ScratchDir dir("missing");
  const std::string scene = dir.write("scene.yaml", sceneText("gone.yaml"));
  try {
    loadScene(scene);
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_EQ(e.file(), scene);
    EXPECT_EQ(e.line(), 7);
    EXPECT_EQ(e.field(), "map");
  }
}

}  // namespace
}  // namespace posh::scene
