// OccupancyMap: the cells of an occupancy-grid image as static geometry, with a signed distance
// field from the exact Euclidean distance transform (util/DistanceTransform.h, the same code as
// the OMPL adapter's GridDistanceField).

#include "posh/scene/OccupancyMap.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "posh/util/DistanceTransform.h"

namespace posh::scene {

OccupancyMap::OccupancyMap(int width, int height, std::vector<Cell> cells, MapSpec spec)
    : width_(width), height_(height), cells_(std::move(cells)), spec_(std::move(spec)) {
  if (width < 1 || height < 1 || width > kMaxMapSide || height > kMaxMapSide ||
      static_cast<std::size_t>(width) * static_cast<std::size_t>(height) > kMaxMapCells) {
    throw std::invalid_argument("OccupancyMap: size " + std::to_string(width) + " x " +
                                std::to_string(height) + " outside the limits");
  }
  if (cells_.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height)) {
    throw std::invalid_argument("OccupancyMap: cell count does not match the size");
  }
  if (!std::isfinite(spec_.resolution) || !(spec_.resolution > 0.0)) {
    throw std::invalid_argument("OccupancyMap: resolution must be finite and > 0");
  }
  if (!spec_.origin.allFinite()) throw std::invalid_argument("OccupancyMap: non-finite origin");
  cos_ = std::cos(spec_.origin.z());
  sin_ = std::sin(spec_.origin.z());
  // The field covers the image plus a border of one unknown cell on every side.
  nx_ = width_ + 2;
  ny_ = height_ + 2;
  std::vector<char> free_mask(static_cast<std::size_t>(nx_) * ny_,
                              spec_.unknown_is_occupied ? 0 : 1);
  for (int j = 0; j < height_; ++j)
    for (int i = 0; i < width_; ++i)
      free_mask[static_cast<std::size_t>(j + 1) * nx_ + (i + 1)] = blocked(i, j) ? 0 : 1;
  const int n[3] = {nx_, ny_, 1};
  const double r = spec_.resolution;
  sdf_ = util::signedDistanceField(free_mask, n, r, r * std::hypot(nx_, ny_));
}

std::shared_ptr<const OccupancyMap> OccupancyMap::fromImage(const PgmImage& image, MapSpec spec) {
  std::vector<Cell> cells(static_cast<std::size_t>(image.width) * image.height);
  const double maxval = image.maxval;
  for (int row = 0; row < image.height; ++row) {
    const int j = image.height - 1 - row;  // image rows run top down, cells bottom up
    for (int i = 0; i < image.width; ++i) {
      const double v = image.pixels[static_cast<std::size_t>(row) * image.width + i];
      const double p = spec.negate ? v / maxval : (maxval - v) / maxval;
      Cell c = Cell::Unknown;
      if (p > spec.occupied_thresh) {
        c = Cell::Occupied;
      } else if (p < spec.free_thresh) {
        c = Cell::Free;
      }
      cells[static_cast<std::size_t>(j) * image.width + i] = c;
    }
  }
  return std::make_shared<const OccupancyMap>(image.width, image.height, std::move(cells),
                                              std::move(spec));
}

bool OccupancyMap::blocked(int i, int j) const {
  const Cell c = cell(i, j);
  return c == Cell::Occupied || (c == Cell::Unknown && spec_.unknown_is_occupied);
}

Eigen::Vector2d OccupancyMap::cellCenter(int i, int j) const {
  const double r = spec_.resolution;
  const double u = (i + 0.5) * r, v = (j + 0.5) * r;
  return {spec_.origin.x() + cos_ * u - sin_ * v, spec_.origin.y() + sin_ * u + cos_ * v};
}

bool OccupancyMap::cellOf(const Eigen::Vector2d& p, int& i, int& j) const {
  const double dx = p.x() - spec_.origin.x(), dy = p.y() - spec_.origin.y();
  const double u = (cos_ * dx + sin_ * dy) / spec_.resolution;
  const double v = (-sin_ * dx + cos_ * dy) / spec_.resolution;
  if (!(u >= 0.0 && u < width_ && v >= 0.0 && v < height_)) return false;
  i = std::min(static_cast<int>(u), width_ - 1);
  j = std::min(static_cast<int>(v), height_ - 1);
  return true;
}

std::vector<Eigen::Vector2d> OccupancyMap::corners() const {
  const double w = width_ * spec_.resolution, h = height_ * spec_.resolution;
  const Eigen::Vector2d o = spec_.origin.head<2>();
  const Eigen::Vector2d ex(cos_, sin_), ey(-sin_, cos_);
  return {o, o + w * ex, o + w * ex + h * ey, o + h * ey};
}

double OccupancyMap::centerDistance(int i, int j) const {
  return sdf_[static_cast<std::size_t>(j + 1) * nx_ + (i + 1)];
}

double OccupancyMap::signedDistance(const Eigen::Vector2d& p, Eigen::Vector2d* gradient) const {
  // Continuous field coordinates relative to the field's cell centres (field cell 0 is the
  // border column left of the image).
  const double r = spec_.resolution;
  const double dx = p.x() - spec_.origin.x(), dy = p.y() - spec_.origin.y();
  const double u = (cos_ * dx + sin_ * dy) / r + 0.5;  // image column i centre -> u = i + 1
  const double v = (-sin_ * dx + cos_ * dy) / r + 0.5;
  // Clamped first so a NaN, infinite or far point cannot overflow the conversion.
  const double uc = u >= 0.0 ? std::min(u, nx_ - 1.0) : 0.0;
  const double vc = v >= 0.0 ? std::min(v, ny_ - 1.0) : 0.0;
  const int i0 = std::min(static_cast<int>(uc), nx_ - 2);
  const int j0 = std::min(static_cast<int>(vc), ny_ - 2);
  const double fx = uc - i0, fy = vc - j0;
  const double* row0 = sdf_.data() + static_cast<std::size_t>(j0) * nx_ + i0;
  const double* row1 = row0 + nx_;
  const double a = row0[0], b = row0[1], c = row1[0], d = row1[1];
  const double value = (1 - fy) * ((1 - fx) * a + fx * b) + fy * ((1 - fx) * c + fx * d);
  if (gradient) {
    // Zero along an axis where the point was clamped: the field is constant out there.
    const double gu = (u == uc) ? ((1 - fy) * (b - a) + fy * (d - c)) / r : 0.0;
    const double gv = (v == vc) ? ((1 - fx) * (c - a) + fx * (d - b)) / r : 0.0;
    *gradient = Eigen::Vector2d(cos_ * gu - sin_ * gv, sin_ * gu + cos_ * gv);
  }
  return value;
}

}  // namespace posh::scene
