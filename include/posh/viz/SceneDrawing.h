#pragma once
// Draws a scene (top-down for 3D) on an SvgCanvas: workspace, obstacles at a time t, the paths
// moving obstacles will follow, start and goal.

#include <string>
#include <vector>

#include "posh/scene/DynamicScene.h"
#include "posh/viz/SvgCanvas.h"

namespace posh::viz {

/// An obstacle's outline in the xy plane: a disc, or a convex polygon.
struct Footprint {
  bool is_disc = false;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double radius = 0.0;
  std::vector<Eigen::Vector2d> polygon;
};

/// Outline of obstacle `o` at pose `pose`, projected on the xy plane.
Footprint footprint(const scene::Obstacle& o, const scene::ObstaclePose& pose);

/// A canvas sized to the scene's workspace.
SvgCanvas makeCanvas(const scene::Scene& scene, double width_px = 800.0);

struct SceneDrawingOptions {
  bool motion_traces = true;  ///< dotted lines of where moving obstacles go over the horizon
  bool labels = true;         ///< obstacle names, start/goal labels
  std::string title;          ///< drawn top-left when non-empty
};

/// Draws `scene` at time t [s].
void drawScene(SvgCanvas& canvas, const scene::DynamicScene& scene, double t,
               const SceneDrawingOptions& options = {});

/// Draws one obstacle at time t with the given SVG style attributes.
void drawObstacle(SvgCanvas& canvas, const scene::Obstacle& o, const scene::ObstaclePose& pose,
                  const std::string& style);

}  // namespace posh::viz
