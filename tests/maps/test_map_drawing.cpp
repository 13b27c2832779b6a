// Pictures of map scenes: the map's cells are drawn under the scene, and obstacles outside their
// presence interval are not drawn.

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "posh/scene/DynamicScene.h"
#include "posh/scene/OccupancyMap.h"
#include "posh/scene/SceneLoader.h"
#include "posh/viz/MapDrawing.h"
#include "posh/viz/SceneDrawing.h"

namespace posh::scene {
namespace {

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(MapDrawing, MapUnderTheSceneAndOnlyPresentObstacles) {
  const auto s = std::make_shared<const Scene>(
      loadScene(std::string(POSH_SOURCE_DIR) + "/scenes/building.yaml"));
  ASSERT_TRUE(s->map);
  const DynamicScene dyn(s);
  viz::SvgCanvas canvas = viz::makeCanvas(*s);
  const std::string map = viz::mapMarkup(*s->map, canvas);
  // Merged runs: far fewer rectangles than blocked cells.
  int blocked = 0;
  for (int j = 0; j < s->map->height(); ++j)
    for (int i = 0; i < s->map->width(); ++i) blocked += s->map->blocked(i, j) ? 1 : 0;
  const std::size_t rects = count(map, "Z");
  EXPECT_GT(rects, 10u);
  EXPECT_LT(rects * 20, static_cast<std::size_t>(blocked));
  // The scene at a time when only some people are there draws exactly those.
  const double t = 0.0;
  std::size_t present = 0;
  for (std::size_t i = 0; i < s->obstacles.size(); ++i) present += dyn.present(i, t) ? 1 : 0;
  ASSERT_LT(present, s->obstacles.size());
  viz::SceneDrawingOptions options;
  options.motion_traces = false;
  viz::drawScene(canvas, dyn, t, options);
  const std::string svg = canvas.str();
  EXPECT_NE(svg.find(map), std::string::npos);
  EXPECT_EQ(count(svg, "fill=\"#e8b06a\""), present);
}

}  // namespace
}  // namespace posh::scene
