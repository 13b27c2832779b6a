// The distance field sampled from an isValid-only checker asks only about states inside the
// state-space bounds, on extents that are not a multiple of the cell (a map checker that
// indexes its grid by the state would read past its end otherwise), and the clearance source
// never hands the checker a state outside the bounds either.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <memory>

#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>

#include "posh/ompl_bridge/CheckerDistance.h"

namespace ob = ompl::base;

namespace {

// Free everywhere except a disc; counts every query outside the bounds (a real map checker
// would index out of range there).
class StrictChecker : public ob::StateValidityChecker {
 public:
  StrictChecker(const ob::SpaceInformationPtr& si, bool clearance) : ob::StateValidityChecker(si) {
    if (clearance) specs_.clearanceComputationType = ob::StateValidityCheckerSpecs::EXACT;
  }
  bool isValid(const ob::State* s) const override { return clearance(s) > 0; }
  double clearance(const ob::State* s) const override {
    if (!si_->satisfiesBounds(s)) ++outside;
    const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
    const auto& b = si_->getStateSpace()->as<ob::RealVectorStateSpace>()->getBounds();
    double sq = 0;
    for (unsigned k = 0; k < si_->getStateDimension(); ++k) {
      const double c = 0.5 * (b.low[k] + b.high[k]);
      sq += (v->values[k] - c) * (v->values[k] - c);
    }
    return std::sqrt(sq) - 1.0;
  }
  mutable std::atomic<int> outside{0};
};

ob::SpaceInformationPtr makeSpace(const std::vector<double>& low, const std::vector<double>& high) {
  auto space = std::make_shared<ob::RealVectorStateSpace>(static_cast<unsigned>(low.size()));
  ob::RealVectorBounds bounds(static_cast<unsigned>(low.size()));
  for (std::size_t k = 0; k < low.size(); ++k) {
    bounds.setLow(static_cast<unsigned>(k), low[k]);
    bounds.setHigh(static_cast<unsigned>(k), high[k]);
  }
  space->setBounds(bounds);
  return std::make_shared<ob::SpaceInformation>(space);
}

struct FieldCase {
  std::vector<double> low, high;
  double cell;
};

}  // namespace

TEST(FieldBounds, SamplerStaysInsideTheBoundsOnAwkwardExtents) {
  const FieldCase cases[] = {
      {{0, 0}, {15, 15}, 0.4},          // 37.5 cells
      {{0, 0}, {10, 7.3}, 0.3},         // non-square, 33.3 x 24.3 cells
      {{-3.1, 2.2}, {4.05, 9.9}, 0.7},  // offset bounds
      {{0, 0}, {1, 0.5}, 0.8},          // smaller than one cell: the 2-cell minimum overhangs
      {{0, 0, 0}, {5.3, 3.7, 2.9}, 0.4},
  };
  for (const auto& c : cases) {
    auto si = makeSpace(c.low, c.high);
    auto checker = std::make_shared<StrictChecker>(si, false);
    si->setStateValidityChecker(checker);
    si->setup();
    posh::ompl_bridge::GridDistanceField field(si, c.cell);
    EXPECT_EQ(checker->outside.load(), 0)
        << "extent " << c.high[0] - c.low[0] << " cell " << c.cell;
    // The field still describes the disc: negative at the centre, positive near a corner.
    Eigen::Vector3d centre = Eigen::Vector3d::Zero(), corner = Eigen::Vector3d::Zero();
    for (std::size_t k = 0; k < c.low.size(); ++k) {
      centre[k] = 0.5 * (c.low[k] + c.high[k]);
      corner[k] = c.low[k] + 0.05;
    }
    if (c.high[0] - c.low[0] > 4) {
      EXPECT_LT(field.minDistance(centre, 0.0), 0.0);
      EXPECT_GT(field.minDistance(corner, 0.0), 0.0);
    }
  }
}

TEST(FieldBounds, ClearanceSourceClampsQueriesToTheBounds) {
  auto si = makeSpace({0, 0}, {15, 11.3});
  auto checker = std::make_shared<StrictChecker>(si, true);
  si->setStateValidityChecker(checker);
  si->setup();
  posh::ompl_bridge::ClearanceDistance source(si);
  posh::distance::ObstacleDistance nearest;
  // On the bound (finite-difference probes straddle it) and well outside it.
  source.minDistance(Eigen::Vector3d(15.0, 5.0, 0.0), 0.0, &nearest);
  source.minDistance(Eigen::Vector3d(-2.0, 20.0, 0.0), 0.0, &nearest);
  EXPECT_EQ(checker->outside.load(), 0);
  EXPECT_TRUE(nearest.gradient.allFinite());
}
