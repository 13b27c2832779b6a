#pragma once
// Occupancy maps in SVG: the blocked cells as one path of rectangles (runs of cells merged
// along rows, equal runs of consecutive rows merged), unknown cells that count as free in a
// lighter shade.

#include <string>

#include "posh/scene/OccupancyMap.h"
#include "posh/viz/SvgCanvas.h"

namespace posh::viz {

/// SVG markup (one or two <path> elements) drawing `map` in `canvas`'s pixel frame.
std::string mapMarkup(const scene::OccupancyMap& map, const SvgCanvas& canvas);

/// Appends mapMarkup() to the canvas.
void drawMap(SvgCanvas& canvas, const scene::OccupancyMap& map);

}  // namespace posh::viz
