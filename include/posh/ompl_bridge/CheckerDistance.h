#pragma once
/// @file
/// Distance sources over plain OMPL validity checkers, so the graph planners work with any app's
/// checker (docs/design.md §7, OMPL):
///  - ClearanceDistance: the checker's clearance() as the signed distance, gradient by central
///    finite differences. For checkers that provide clearance (specs != NONE); with an app's
///    TimedValidityChecker, its clearanceAt at the query's time.
///  - GridDistanceField: isValid() sampled on a grid over the state-space bounds, turned into a
///    signed Euclidean distance field (exact distance transform), bilinear / trilinear
///    interpolation with its analytic gradient. For isValid-only checkers.
/// Both report one pseudo-obstacle (index 0) and ignore time: an OMPL checker has no clock. The
/// checker's own notion of the robot's extent is inside its clearance / validity, so planners use
/// robot radius 0 with these sources.

#include <functional>
#include <memory>
#include <vector>

#include <ompl/base/SpaceInformation.h>

#include "posh/distance/DistanceSource.h"
#include "posh/util/Limits.h"

namespace posh::ompl_bridge {

class TimedValidityChecker;  // posh/ompl_bridge/TimedValidity.h

/// A source whose world is one pseudo-obstacle (index 0): an OMPL checker's clearance or a
/// field sampled from it. distances() is its minDistance() when that is below the cut-off.
class PseudoObstacleSource : public distance::DistanceSource {
 public:
  void distances(const Eigen::Vector3d& p, double cutoff, double t,
                 std::vector<distance::ObstacleDistance>& out) const final;
};

class ClearanceDistance final : public PseudoObstacleSource {
 public:
  /// @param timed when given (it outlives this source), its clearanceAt(·, t) at the query's
  /// time t instead of si's clearance() (now). @param step finite-difference step [m].
  explicit ClearanceDistance(ompl::base::SpaceInformationPtr si,
                             const TimedValidityChecker* timed = nullptr, double step = 1e-4);
  ~ClearanceDistance() override;

  double minDistance(const Eigen::Vector3d& p, double t,
                     distance::ObstacleDistance* nearest = nullptr) const override;
  int dimension() const override { return dim_; }

 private:
  double clearance(const Eigen::Vector3d& p, double t) const;
  ompl::base::SpaceInformationPtr si_;
  const TimedValidityChecker* timed_;
  int dim_;
  double step_;
  ompl::base::State* scratch_;
};

class GridDistanceField final : public PseudoObstacleSource {
 public:
  /// Whether a state is valid (the grid's samples).
  using Validity = std::function<bool(const ompl::base::State*)>;
  /// Samples `valid` (default: si's validity checker) at the centres of a grid with cells of
  /// `cell` metres over the state-space bounds (at most `max_cells` cells in all; the cell
  /// grows to fit).
  /// @throws std::invalid_argument if the space is not a 2D/3D RealVectorStateSpace.
  GridDistanceField(const ompl::base::SpaceInformationPtr& si, double cell,
                    std::size_t max_cells = util::kMaxDistanceFieldCells,
                    const Validity& valid = {});

  /// The number of cells a field of `cell` metres over si's bounds has (at least 2 per axis),
  /// as a double so that no extent / cell ratio overflows; +inf for a non-finite ratio.
  /// @throws std::invalid_argument as the constructor.
  static double cellCount(const ompl::base::SpaceInformationPtr& si, double cell);

  double minDistance(const Eigen::Vector3d& p, double t,
                     distance::ObstacleDistance* nearest = nullptr) const override;
  int dimension() const override { return dim_; }

  double cellSize() const { return cell_; }
  /// Signed distance [m] and gradient at p by interpolation.
  double evaluate(const Eigen::Vector3d& p, Eigen::Vector3d* gradient) const;

 private:
  double at(int i, int j, int k) const;
  int dim_;
  double cell_ = 0.1;
  Eigen::Vector3d lower_ = Eigen::Vector3d::Zero();
  int n_[3] = {1, 1, 1};
  std::vector<double> sdf_;  // signed distance at cell centres [m], x fastest
};

}  // namespace posh::ompl_bridge
