#include "posh/viz/MapDrawing.h"

#include <cmath>
#include <cstdio>
#include <vector>

namespace posh::viz {

namespace {

using scene::OccupancyMap;

void appendPoint(std::string& d, const Eigen::Vector2d& p) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.1f %.1f", p.x(), p.y());
  d += buf;
}

// Path data for the cells where `pick` holds: runs along rows, a run continued upwards while
// the next rows have the same run.
template <typename Pick>
std::string cellsPath(const OccupancyMap& map, const SvgCanvas& canvas, Pick pick) {
  const int w = map.width(), h = map.height();
  std::vector<char> done(static_cast<std::size_t>(w) * h, 0);
  const double r = map.resolution();
  const auto& o = map.spec().origin;
  const double c = std::cos(o.z()), s = std::sin(o.z());
  auto world = [&](double u, double v) {  // map-frame cell units -> world
    return Eigen::Vector2d(o.x() + r * (c * u - s * v), o.y() + r * (s * u + c * v));
  };
  std::string d;
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      if (done[static_cast<std::size_t>(j) * w + i] || !pick(i, j)) continue;
      int i1 = i;
      while (i1 + 1 < w && pick(i1 + 1, j) && !done[static_cast<std::size_t>(j) * w + i1 + 1]) ++i1;
      int j1 = j;
      auto same_run = [&](int row) {
        for (int k = i; k <= i1; ++k)
          if (!pick(k, row) || done[static_cast<std::size_t>(row) * w + k]) return false;
        return true;
      };
      while (j1 + 1 < h && same_run(j1 + 1)) ++j1;
      for (int row = j; row <= j1; ++row)
        for (int k = i; k <= i1; ++k) done[static_cast<std::size_t>(row) * w + k] = 1;
      d += 'M';
      appendPoint(d, canvas.toPixel(world(i, j)));
      d += 'L';
      appendPoint(d, canvas.toPixel(world(i1 + 1, j)));
      d += 'L';
      appendPoint(d, canvas.toPixel(world(i1 + 1, j1 + 1)));
      d += 'L';
      appendPoint(d, canvas.toPixel(world(i, j1 + 1)));
      d += 'Z';
    }
  }
  return d;
}

}  // namespace

std::string mapMarkup(const OccupancyMap& map, const SvgCanvas& canvas) {
  std::string out;
  const std::string blocked =
      cellsPath(map, canvas, [&](int i, int j) { return map.blocked(i, j); });
  if (!blocked.empty()) {
    out += "<path d=\"" + blocked + "\" fill=\"#4a4a4a\" stroke=\"none\"/>\n";
  }
  if (!map.spec().unknown_is_occupied) {
    const std::string unknown = cellsPath(
        map, canvas, [&](int i, int j) { return map.cell(i, j) == OccupancyMap::Cell::Unknown; });
    if (!unknown.empty()) {
      out += "<path d=\"" + unknown + "\" fill=\"#d8d8d0\" stroke=\"none\"/>\n";
    }
  }
  return out;
}

void drawMap(SvgCanvas& canvas, const scene::OccupancyMap& map) {
  canvas.raw(mapMarkup(map, canvas));
}

}  // namespace posh::viz
