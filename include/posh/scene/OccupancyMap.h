#pragma once
// A 2D occupancy-grid map as static geometry of a scene: the ROS map_server format (a YAML file
// naming a PGM image, resolution, origin, negate, occupied_thresh, free_thresh), turned into a
// signed Euclidean distance field over the cells (util::signedDistanceField) that is
// interpolated bilinearly, with the interpolant's own gradient.
//
// Cell (i, j): column i from the left of the image, row j from the BOTTOM of the image (image
// row height-1-j), centred at origin + R(yaw) * ((i + 0.5) r, (j + 0.5) r). The field is computed
// over the image plus a one-cell border of unknown cells, so with unknown = occupied the map's
// edge is a wall. Beyond that border the field is extended by clamping (constant along the
// outward normal): maps are meant to cover the workspace.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "posh/scene/SceneLimits.h"

namespace posh::scene {

/// Limits that protect the loader from hostile or mistaken inputs (sizes: SceneLimits.h).
constexpr std::size_t kMaxMapFileBytes = std::size_t{32} << 20;  ///< image file size [bytes]
constexpr std::size_t kMaxMapCells = limits::kMaxMapCells;       ///< width * height (4 Mi cells)
constexpr int kMaxMapSide = limits::kMaxMapSide;                 ///< width or height [cells]

/// A grey-level image as read from a PGM file: rows top first, values in [0, maxval].
struct PgmImage {
  int width = 0;
  int height = 0;
  int maxval = 255;
  std::vector<std::uint16_t> pixels;  ///< width * height, row-major, top row first
};

/// Reads a binary (P5, 8 or 16 bit) or ASCII (P2) PGM file. Throws SceneError naming the file,
/// the line (P2 values, header fields) and the field ("magic", "width", "pixels", ...) for a
/// missing/unreadable file, a file over `max_bytes`, a bad header, more than `max_cells` pixels
/// or a side over kMaxMapSide, and truncated or excess pixel data. Nothing is allocated before
/// the header has been checked against the file size.
PgmImage readPgm(const std::string& path, std::size_t max_bytes = kMaxMapFileBytes,
                 std::size_t max_cells = kMaxMapCells);
/// The same from bytes in memory; `name` is used in error messages only.
PgmImage parsePgm(const std::string& bytes, const std::string& name,
                  std::size_t max_cells = kMaxMapCells);

/// The map_server keys, plus how unknown cells count. Thresholds apply to the occupancy
/// probability p = (maxval - v) / maxval (negate: v / maxval): p > occupied_thresh is occupied,
/// p < free_thresh free, anything else unknown (map_server's trinary mode).
struct MapSpec {
  std::string reference;     ///< how the scene named the map ("building.yaml"), "" if inline
  std::string yaml_path;     ///< the map YAML file as opened, "" if inline
  std::string image;         ///< `image` as written
  std::string image_path;    ///< the image file as opened (resolved against the YAML's folder)
  double resolution = 0.05;  ///< cell edge [m]
  Eigen::Vector3d origin =
      Eigen::Vector3d::Zero();  ///< x [m], y [m], yaw [rad] of cell (0, 0)'s corner
  bool negate = false;
  double occupied_thresh = 0.65;
  double free_thresh = 0.196;
  bool unknown_is_occupied = true;
};

class OccupancyMap;

/// Reads a map_server YAML file (and its image) on its own, e.g. to size a workspace to it.
/// Throws SceneError.
std::shared_ptr<const OccupancyMap> loadMapFile(const std::string& yaml_path);

/// The same map, named as a scene written into `folder` names it: a map file's reference (or an
/// inline map's image) relative to that folder, so that the written scene loads it from there.
std::shared_ptr<const OccupancyMap> mapWrittenFrom(const OccupancyMap& map,
                                                   const std::string& folder);

class OccupancyMap {
 public:
  enum class Cell : std::uint8_t { Free = 0, Occupied = 1, Unknown = 2 };

  /// Cells bottom row first (index j * width + i). Throws std::invalid_argument for sizes
  /// outside the limits, a cell count that does not match, or resolution <= 0 / non-finite.
  OccupancyMap(int width, int height, std::vector<Cell> cells, MapSpec spec);

  /// Classifies an image's pixels with the spec's thresholds.
  static std::shared_ptr<const OccupancyMap> fromImage(const PgmImage& image, MapSpec spec);

  int width() const { return width_; }
  int height() const { return height_; }
  double resolution() const { return spec_.resolution; }
  const MapSpec& spec() const { return spec_; }

  Cell cell(int i, int j) const { return cells_[static_cast<std::size_t>(j) * width_ + i]; }
  /// Occupied, or unknown counted as occupied.
  bool blocked(int i, int j) const;
  /// World position of the centre of cell (i, j) [m].
  Eigen::Vector2d cellCenter(int i, int j) const;
  /// Cell containing world point p, or false if p lies outside the image.
  bool cellOf(const Eigen::Vector2d& p, int& i, int& j) const;
  /// World corners of the map's rectangle (counter-clockwise from the origin corner) [m].
  std::vector<Eigen::Vector2d> corners() const;

  /// Signed distance [m] from p to the blocked cells (negative inside), bilinear in the values
  /// at the cell centres; `gradient` (if given) receives the interpolant's own derivative.
  double signedDistance(const Eigen::Vector2d& p, Eigen::Vector2d* gradient = nullptr) const;
  /// The field's value at the centre of cell (i, j) of the image [m].
  double centerDistance(int i, int j) const;

 private:
  int width_ = 0, height_ = 0;
  std::vector<Cell> cells_;
  MapSpec spec_;
  double cos_ = 1.0, sin_ = 0.0;  // of the origin yaw
  int nx_ = 0, ny_ = 0;           // field size: the image plus a one-cell border
  std::vector<double> sdf_;       // at field cell centres [m], x fastest
};

}  // namespace posh::scene
