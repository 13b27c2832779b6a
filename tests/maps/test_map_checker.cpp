// The OMPL validity checker and motion validator over a scene with an occupancy map, compared
// with the map's own cells.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <random>

#include "maps/map_test_util.h"
#include "posh/ompl_bridge/OmplScene.h"
#include "posh/scene/OccupancyMap.h"
#include "posh/scene/SceneLoader.h"

namespace posh::scene {
namespace {

using maps_test::pgmFromRows;
using maps_test::ScratchDir;

// A scene of `rows` (0.25 m cells, origin 0) with no obstacles, its OMPL space information
// and POSH's checker on it.
struct MapWorld {
  std::shared_ptr<const Scene> scene;
  ompl::base::SpaceInformationPtr si;
  std::shared_ptr<ompl_bridge::SceneValidityChecker> checker;
};

MapWorld mapWorld(const ScratchDir& dir, const std::vector<std::string>& rows,
                  const std::string& upper, const std::string& robot) {
  dir.write("m.pgm", pgmFromRows(rows));
  dir.write("m.yaml", "image: m.pgm\nresolution: 0.25\norigin: [0, 0, 0]\n");
  const std::string file = dir.write(
      "s.yaml", "name: map_world\nworkspace: {dimension: 2, lower: [0, 0], upper: " + upper +
                    "}\nrobot: " + robot +
                    "\nstart: [0.6, 0.6]\ngoal: [5.9, 0.6]\n"
                    "horizon: {duration: 10, dt: 0.5}\nmap: m.yaml\nobstacles: []\n");
  MapWorld w;
  w.scene = std::make_shared<const Scene>(loadScene(file));
  w.si = ompl_bridge::makeSpaceInformation(std::make_shared<DynamicScene>(w.scene));
  w.checker =
      std::dynamic_pointer_cast<ompl_bridge::SceneValidityChecker>(w.si->getStateValidityChecker());
  return w;
}

TEST(MapChecker, ValidityAgreesWithTheMapCells) {
  ScratchDir dir("checker");
  // A room with a pillar and an unknown patch, 0.25 m cells.
  const std::vector<std::string> rows = {
      "##########################",  //
      "#........................#",  //
      "#....###.................#",  //
      "#....###........???......#",  //
      "#...............???......#",  //
      "#........................#",  //
      "#.............#..........#",  //
      "##########################",
  };
  const auto [s, si, checker] = mapWorld(dir, rows, "[6.5, 2]", "{radius: 0.1, max_speed: 1.0}");
  ASSERT_TRUE(checker);
  const OccupancyMap& map = *s->map;
  const double radius = s->robot.radius;
  int blocked = 0, free = 0;
  for (int j = 0; j < map.height(); ++j) {
    for (int i = 0; i < map.width(); ++i) {
      const Eigen::Vector2d c = map.cellCenter(i, j);
      const Vec3 p(c.x(), c.y(), 0.0);
      // Brute force over the cells: distance from this centre to the nearest blocked centre.
      double nearest = std::numeric_limits<double>::infinity();
      for (int b = 0; b < map.height(); ++b)
        for (int a = 0; a < map.width(); ++a)
          if (map.blocked(a, b))
            nearest = std::min(nearest, map.resolution() * std::hypot(a - i, b - j));
      if (map.blocked(i, j)) {
        ++blocked;
        EXPECT_FALSE(checker->isValidAt(p, 0.0)) << i << ", " << j;
      } else {
        ++free;
        const bool expected = nearest - 0.5 * map.resolution() >= radius;
        EXPECT_EQ(checker->isValidAt(p, 0.0), expected) << i << ", " << j;
      }
    }
  }
  EXPECT_GT(blocked, 60);
  EXPECT_GT(free, 100);
  // The motion validator: a segment through the pillar fails, one along the free corridor
  // passes, one through the unknown patch fails (unknown = occupied).
  const auto mv = si->getMotionValidator();
  ompl::base::ScopedState<> a(si), b(si);
  auto seg = [&](double x0, double y0, double x1, double y1) {
    a[0] = x0;
    a[1] = y0;
    b[0] = x1;
    b[1] = y1;
    return mv->checkMotion(a.get(), b.get());
  };
  EXPECT_FALSE(seg(0.6, 1.25, 2.5, 1.25));  // through the pillar (x 1.25..2, y 1..1.5)
  EXPECT_TRUE(seg(0.6, 0.6, 3.2, 0.6));
  EXPECT_FALSE(seg(3.5, 1.0, 5.0, 1.0));  // through the unknown patch (x 4..4.75, y 0.75..1.25)
}

// The motion validator against brute force on a map. The map's clearance is bilinear in cell
// samples of a distance function, so its slope reaches sqrt(2) (1.31 measured on this map) and
// conservative advancement must step by c / (sqrt(2) v). Stepping by c / v is not safe in
// principle; on these random segments it was not seen to miss (a miss needs a dip into a wall
// shorter than one step), so this is the brute-force check of the property, not a reproduction.
// Every segment whose 1 mm samples go deeper than the tolerance (1 mm) must be rejected.
TEST(MapChecker, MotionValidatorRejectsEverySegmentDenseSamplingFindsInCollision) {
  ScratchDir dir("motion");
  const std::vector<std::string> rows = {
      "################################",  //
      "#..............................#",  //
      "#...#....#.....##......#.......#",  //
      "#..........#.........#.....#...#",  //
      "#....#..........#..............#",  //
      "#........#...#.......##....#...#",  //
      "#..#...........#...........#...#",  //
      "#.......#............#.........#",  //
      "################################",
  };
  const auto [s, si, checker] = mapWorld(dir, rows, "[8, 2.25]", "{radius: 0.05, max_speed: 1.0}");
  ASSERT_TRUE(checker);
  EXPECT_DOUBLE_EQ(checker->clearanceLipschitz(), std::sqrt(2.0));
  const auto mv = si->getMotionValidator();
  ompl::base::ScopedState<> a(si), b(si);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(0.3, 7.7), uy(0.3, 1.95);
  int colliding = 0, rejected = 0;
  for (int n = 0; n < 3000; ++n) {
    const Vec3 p(ux(rng), uy(rng), 0.0);
    const Vec3 q = p + 1.5 * Vec3(ux(rng) / 7.7 - 0.5, uy(rng) / 1.95 - 0.5, 0.0);
    if (!s->workspace.contains(q) || !checker->isValidAt(p, 0.0)) continue;
    const double length = (q - p).norm();
    const int samples = static_cast<int>(length / 1e-3) + 1;
    double deepest = std::numeric_limits<double>::infinity();
    for (int k = 0; k <= samples; ++k) {
      deepest = std::min(deepest, checker->clearanceAt(p + (q - p) * (k / double(samples)), 0.0));
    }
    if (!(deepest < -1e-3)) continue;
    ++colliding;
    a[0] = p.x();
    a[1] = p.y();
    b[0] = q.x();
    b[1] = q.y();
    const bool accepted = mv->checkMotion(a.get(), b.get());
    if (!accepted) ++rejected;
    EXPECT_FALSE(accepted) << "(" << p.x() << ", " << p.y() << ") -> (" << q.x() << ", " << q.y()
                           << "): 1 mm samples reach " << deepest << " m";
  }
  EXPECT_GT(colliding, 300);
  EXPECT_EQ(rejected, colliding);
}

}  // namespace
}  // namespace posh::scene
