// The OMPL validity checker and motion validator over a scene with an occupancy map, compared
// with the map's own cells.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>

#include "maps/map_test_util.h"
#include "posh/ompl_bridge/OmplScene.h"
#include "posh/scene/OccupancyMap.h"
#include "posh/scene/SceneLoader.h"

namespace posh::scene {
namespace {

using maps_test::pgmFromRows;
using maps_test::ScratchDir;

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
  dir.write("m.pgm", pgmFromRows(rows));
  dir.write("m.yaml", "image: m.pgm\nresolution: 0.25\norigin: [0, 0, 0]\n");
  const std::string scene =
      dir.write("s.yaml",
                "name: checker\nworkspace: {dimension: 2, lower: [0, 0], upper: [6.5, 2]}\n"
                "robot: {radius: 0.1, max_speed: 1.0}\nstart: [0.6, 0.6]\ngoal: [5.9, 0.6]\n"
                "horizon: {duration: 10, dt: 0.5}\nmap: m.yaml\nobstacles: []\n");
  auto s = std::make_shared<const Scene>(loadScene(scene));
  auto dyn = std::make_shared<DynamicScene>(s);
  const auto si = ompl_bridge::makeSpaceInformation(dyn);
  const auto checker =
      std::dynamic_pointer_cast<ompl_bridge::SceneValidityChecker>(si->getStateValidityChecker());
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

}  // namespace
}  // namespace posh::scene
