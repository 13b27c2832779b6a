#include "posh/ompl_bridge/TimedValidity.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <ompl/base/spaces/RealVectorStateSpace.h>

#include "posh/ompl_bridge/OmplScene.h"

namespace posh::ompl_bridge {

namespace ob = ompl::base;
using distance::ObstacleDistance;

namespace {

int dimensionOf(const ob::SpaceInformationPtr& si) {
  const auto* rv = dynamic_cast<const ob::RealVectorStateSpace*>(si->getStateSpace().get());
  if (rv == nullptr || (rv->getDimension() != 2 && rv->getDimension() != 3)) {
    throw std::invalid_argument("a timed checker's distances need a 2D/3D RealVectorStateSpace");
  }
  return static_cast<int>(rv->getDimension());
}

}  // namespace

double TimedValidityChecker::clearanceAt(const ob::State*, double) const {
  return 0.0;
}

bool checkTimedMotion(const ob::SpaceInformation& si, const TimedValidityChecker& checker,
                      const ob::State* a, double ta, const ob::State* b, double tb,
                      std::pair<ob::State*, double>* last_valid) {
  const unsigned n = std::max(1u, si.getStateSpace()->validSegmentCount(a, b));
  ob::State* x = si.allocState();
  bool ok = true;
  double last = 0.0;
  for (unsigned k = 1; k <= n; ++k) {
    const double f = static_cast<double>(k) / n;
    si.getStateSpace()->interpolate(a, b, f, x);
    if (!si.satisfiesBounds(x) || !checker.isValidAt(x, ta + f * (tb - ta))) {
      ok = false;
      break;
    }
    last = f;
  }
  if (!ok && last_valid) {
    if (last_valid->first) si.getStateSpace()->interpolate(a, b, last, last_valid->first);
    last_valid->second = last;
  }
  si.freeState(x);
  return ok;
}

// ---- TimedGridField -------------------------------------------------------------------------

TimedGridField::TimedGridField(ob::SpaceInformationPtr si, const TimedValidityChecker* checker,
                               double cell, double period)
    : si_(std::move(si)), checker_(checker), dim_(dimensionOf(si_)), cell_(cell), period_(period) {
  if (!(period > 0) || !std::isfinite(period)) {
    throw std::invalid_argument("TimedGridField: the period between fields must be > 0 s");
  }
  // The first field now: a bad cell or unbounded space is an error at construction, not at the
  // first query.
  field(static_cast<long>(std::floor(checker_->now() / period_)));
}

const GridDistanceField& TimedGridField::field(long k) const {
  auto it = fields_.find(k);
  if (it == fields_.end()) {
    const double t = static_cast<double>(k) * period_;
    const TimedValidityChecker* checker = checker_;
    auto f = std::make_unique<GridDistanceField>(
        si_, cell_, util::kMaxDistanceFieldCells,
        [checker, t](const ob::State* s) { return checker->isValidAt(s, t); });
    it = fields_.emplace(k, std::move(f)).first;
  }
  return *it->second;
}

double TimedGridField::minDistance(const Eigen::Vector3d& p, double t,
                                   ObstacleDistance* nearest) const {
  const double u = t / period_;
  const long k = static_cast<long>(std::floor(u));
  const double w = u - static_cast<double>(k);  // weight of the later field
  Eigen::Vector3d g0, g1;
  const double v0 = field(k).evaluate(p, &g0);
  const double v1 = w > 0.0 ? field(k + 1).evaluate(p, &g1) : v0;
  if (w <= 0.0) g1 = g0;
  const double v = (1.0 - w) * v0 + w * v1;
  if (nearest) {
    nearest->obstacle = 0;
    nearest->distance = v;
    nearest->gradient = (1.0 - w) * g0 + w * g1;
  }
  return v;
}

}  // namespace posh::ompl_bridge
