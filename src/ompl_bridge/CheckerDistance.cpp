#include "posh/ompl_bridge/CheckerDistance.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <ompl/base/spaces/RealVectorStateSpace.h>

#include "posh/ompl_bridge/OmplScene.h"
#include "posh/ompl_bridge/TimedValidity.h"
#include "posh/util/DistanceTransform.h"

namespace posh::ompl_bridge {

using namespace posh::scene;  // the bridge is the OMPL face of the scene layer

namespace ob = ompl::base;
using distance::ObstacleDistance;

namespace {

int realVectorDimension(const ob::SpaceInformationPtr& si) {
  const auto* rv = dynamic_cast<const ob::RealVectorStateSpace*>(si->getStateSpace().get());
  if (rv == nullptr || (rv->getDimension() != 2 && rv->getDimension() != 3)) {
    throw std::invalid_argument(
        "distance from a validity checker needs a 2D/3D "
        "RealVectorStateSpace");
  }
  return static_cast<int>(rv->getDimension());
}

}  // namespace

void PseudoObstacleSource::distances(const Eigen::Vector3d& p, double cutoff, double t,
                                     std::vector<ObstacleDistance>& out) const {
  out.clear();
  ObstacleDistance d;
  if (minDistance(p, t, &d) < cutoff) out.push_back(d);
}

// ---- ClearanceDistance ----------------------------------------------------------------------

ClearanceDistance::ClearanceDistance(ob::SpaceInformationPtr si, const TimedValidityChecker* timed,
                                     double step)
    : si_(std::move(si)),
      timed_(timed),
      dim_(realVectorDimension(si_)),
      step_(step),
      scratch_(si_->allocState()) {}

ClearanceDistance::~ClearanceDistance() {
  si_->freeState(scratch_);
}

double ClearanceDistance::clearance(const Eigen::Vector3d& p, double t) const {
  // The optimiser's iterates (and the finite-difference probes around them) may leave the
  // bounds; the app's checker is only asked about the nearest state inside them, and the
  // workspace-bounds factor is what pulls the iterate back.
  Eigen::Vector3d q = p;
  const auto& bounds = si_->getStateSpace()->as<ob::RealVectorStateSpace>()->getBounds();
  for (int k = 0; k < dim_; ++k) q[k] = std::clamp(q[k], bounds.low[k], bounds.high[k]);
  fromPosition(q, dim_, scratch_);
  return timed_ ? timed_->clearanceAt(scratch_, t)
                : si_->getStateValidityChecker()->clearance(scratch_);
}

double ClearanceDistance::minDistance(const Eigen::Vector3d& p, double t,
                                      ObstacleDistance* nearest) const {
  const double c = clearance(p, t);
  if (nearest) {
    nearest->obstacle = 0;
    nearest->distance = c;
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    for (int k = 0; k < dim_; ++k) {
      Eigen::Vector3d a = p, b = p;
      a[k] += step_;
      b[k] -= step_;
      g[k] = (clearance(a, t) - clearance(b, t)) / (2.0 * step_);
    }
    nearest->gradient = g;  // derivative of the clearance, as the hinge's Jacobian needs
  }
  return c;
}

// ---- GridDistanceField ----------------------------------------------------------------------

double GridDistanceField::cellCount(const ob::SpaceInformationPtr& si, double cell) {
  const int dim = realVectorDimension(si);
  const auto& bounds = si->getStateSpace()->as<ob::RealVectorStateSpace>()->getBounds();
  double total = 1.0;
  for (int k = 0; k < dim; ++k) {
    const double n = std::max(2.0, std::ceil((bounds.high[k] - bounds.low[k]) / cell));
    if (!std::isfinite(n)) return std::numeric_limits<double>::infinity();
    total *= n;
  }
  return total;
}

GridDistanceField::GridDistanceField(const ob::SpaceInformationPtr& si, double cell,
                                     std::size_t max_cells, const Validity& validity)
    : dim_(realVectorDimension(si)) {
  if (!(cell > 0) || !std::isfinite(cell)) {
    throw std::invalid_argument("GridDistanceField: cell size must be > 0");
  }
  const auto& bounds = si->getStateSpace()->as<ob::RealVectorStateSpace>()->getBounds();
  Eigen::Vector3d extent = Eigen::Vector3d::Zero();
  for (int k = 0; k < dim_; ++k) {
    lower_[k] = bounds.low[k];
    extent[k] = bounds.high[k] - bounds.low[k];
  }
  for (int k = 0; k < dim_; ++k) {
    if (!std::isfinite(extent[k])) {
      throw std::invalid_argument(
          "GridDistanceField: the state-space bounds must have a finite extent");
    }
  }
  // Counted in doubles: a fine cell on wide bounds overflows any integer count.
  while (!(cellCount(si, cell) <= static_cast<double>(max_cells))) cell *= 1.25;
  for (int k = 0; k < dim_; ++k) {
    n_[k] = std::max(2, static_cast<int>(std::ceil(extent[k] / cell)));
  }
  cell_ = cell;
  // The n cells span a little more than the extent (n = ceil(extent / cell)): centre the grid on
  // the bounds so the overhang is split between both ends, and every cell centre is inside the
  // bounds whenever the overhang is below one cell. Samples are clamped to the bounds as well
  // (the 2-cell minimum, rounding), because an app's checker may index its own map by the
  // state and is only required to answer for states inside the bounds.
  Eigen::Vector3d upper = lower_;
  for (int k = 0; k < dim_; ++k) {
    upper[k] = bounds.high[k];
    lower_[k] -= 0.5 * (n_[k] * cell_ - extent[k]);
  }
  const std::size_t total = static_cast<std::size_t>(n_[0]) * n_[1] * n_[2];
  std::vector<char> valid(total);
  ob::State* s = si->allocState();
  for (int k = 0; k < n_[2]; ++k) {
    for (int j = 0; j < n_[1]; ++j) {
      for (int i = 0; i < n_[0]; ++i) {
        Eigen::Vector3d p = lower_ + cell_ * Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5);
        for (int a = 0; a < dim_; ++a) p[a] = std::clamp(p[a], bounds.low[a], upper[a]);
        if (dim_ == 2) p.z() = 0;
        fromPosition(p, dim_, s);
        const bool ok = validity ? validity(s) : si->getStateValidityChecker()->isValid(s);
        valid[(static_cast<std::size_t>(k) * n_[1] + j) * n_[0] + i] = ok ? 1 : 0;
      }
    }
  }
  si->freeState(s);
  // Outside: distance to the nearest invalid cell; inside: minus the distance to the nearest
  // valid one (util::signedDistanceField puts the zero level between the two cell centres).
  sdf_ = util::signedDistanceField(valid, n_, cell_, extent.norm() + cell_);
}

double GridDistanceField::at(int i, int j, int k) const {
  i = std::clamp(i, 0, n_[0] - 1);
  j = std::clamp(j, 0, n_[1] - 1);
  k = std::clamp(k, 0, n_[2] - 1);
  return sdf_[(static_cast<std::size_t>(k) * n_[1] + j) * n_[0] + i];
}

double GridDistanceField::evaluate(const Eigen::Vector3d& p, Eigen::Vector3d* gradient) const {
  // Continuous cell coordinates of p relative to the cell centres.
  double u[3] = {0, 0, 0};
  int i0[3] = {0, 0, 0};
  double f[3] = {0, 0, 0};
  for (int a = 0; a < dim_; ++a) {
    u[a] = std::clamp((p[a] - lower_[a]) / cell_ - 0.5, 0.0, n_[a] - 1.0);
    i0[a] = std::min(static_cast<int>(std::floor(u[a])), std::max(0, n_[a] - 2));
    f[a] = u[a] - i0[a];
  }
  double value = 0.0;
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  const int corners = dim_ == 2 ? 4 : 8;
  for (int c = 0; c < corners; ++c) {
    const int di = c & 1, dj = (c >> 1) & 1, dk = (c >> 2) & 1;
    const double v = at(i0[0] + di, i0[1] + dj, i0[2] + dk);
    const double wx = di ? f[0] : 1 - f[0];
    const double wy = dj ? f[1] : 1 - f[1];
    const double wz = dim_ == 3 ? (dk ? f[2] : 1 - f[2]) : 1.0;
    value += wx * wy * wz * v;
    g.x() += (di ? 1.0 : -1.0) * wy * wz * v;
    g.y() += (dj ? 1.0 : -1.0) * wx * wz * v;
    if (dim_ == 3) g.z() += (dk ? 1.0 : -1.0) * wx * wy * v;
  }
  if (gradient) *gradient = g / cell_;
  return value;
}

double GridDistanceField::minDistance(const Eigen::Vector3d& p, double,
                                      ObstacleDistance* nearest) const {
  Eigen::Vector3d g;
  const double v = evaluate(p, &g);
  if (nearest) {
    nearest->obstacle = 0;
    nearest->distance = v;
    // The interpolant's own gradient (about unit length away from the medial axis), so the
    // planner's Jacobians match its values exactly.
    nearest->gradient = g;
  }
  return v;
}

}  // namespace posh::ompl_bridge
