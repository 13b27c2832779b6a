#pragma once
/// @file
/// An application's own moving world, as the graph planners use it (docs/design.md §4): an OMPL
/// validity checker that can also answer for a state at a time t [s] of the application's clock.
///
///   class MyWorld : public posh::ompl_bridge::TimedValidityChecker {
///     double now() const override { return clock_; }
///     bool isValidAt(const ob::State* s, double t) const override { ... where my obstacles are at
///     t }
///   };
///
/// With such a checker the graph planners' obstacle factors read the world at their own times
/// (unless prediction = none), an online step reads it as time advances, and the plan's check
/// takes every segment at the times the robot traverses it. What the checker answers for a
/// future t is the application's own prediction of its obstacles. OMPL's other planners see an
/// ordinary checker: isValid() and clearance() answer for now().
///
/// Distance sources over it: ClearanceDistance given the checker (clearanceAt with
/// finite-difference gradients) when the specs say clearance is computed, TimedGridField
/// (isValidAt sampled on a grid at the times the graph needs, linear in time between them)
/// otherwise.

#include <map>
#include <memory>
#include <utility>

#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>

#include "posh/distance/DistanceSource.h"
#include "posh/ompl_bridge/CheckerDistance.h"

namespace posh::ompl_bridge {

class TimedValidityChecker : public ompl::base::StateValidityChecker {
 public:
  explicit TimedValidityChecker(const ompl::base::SpaceInformationPtr& si)
      : ompl::base::StateValidityChecker(si) {}

  /// The application's current time [s]: where a plan starts, what isValid() answers for.
  virtual double now() const = 0;
  /// Whether `state` is valid at time t [s] (t >= now() for what the planners ask).
  virtual bool isValidAt(const ompl::base::State* state, double t) const = 0;
  /// Signed clearance of `state` at time t [m]; only asked when the specs say clearance is
  /// computed (specs_.clearanceComputationType != NONE). Default 0, as OMPL's clearance().
  virtual double clearanceAt(const ompl::base::State* state, double t) const;

  bool isValid(const ompl::base::State* state) const override { return isValidAt(state, now()); }
  double clearance(const ompl::base::State* state) const override {
    return clearanceAt(state, now());
  }
};

/// The straight motion from `a` at time ta to `b` at time tb [s], checked as OMPL's discrete
/// validator checks a motion (the space's validSegmentCount(a, b) sub-segments, states in
/// bounds) but each state at its own time, interpolated linearly. On failure `last_valid`, if
/// given, receives the last valid state and its fraction of the motion.
bool checkTimedMotion(const ompl::base::SpaceInformation& si, const TimedValidityChecker& checker,
                      const ompl::base::State* a, double ta, const ompl::base::State* b, double tb,
                      std::pair<ompl::base::State*, double>* last_valid = nullptr);

/// isValidAt sampled into signed distance fields (GridDistanceField) at times k * period [s]
/// on the checker's clock, each made the first time a query needs it; a query at t is linear in
/// time between the two fields around t. forget() drops them (the application's world may have
/// changed): the graph planners call it at every solve, so each solve samples the world anew.
class TimedGridField final : public PseudoObstacleSource {
 public:
  /// @param checker outlives this source. @param cell grid cell [m]. @param period time between
  /// fields [s] (the graph's dt).
  TimedGridField(ompl::base::SpaceInformationPtr si, const TimedValidityChecker* checker,
                 double cell, double period);

  double minDistance(const Eigen::Vector3d& p, double t,
                     distance::ObstacleDistance* nearest = nullptr) const override;
  int dimension() const override { return dim_; }

  void forget() { fields_.clear(); }
  /// Fields sampled since the last forget().
  std::size_t fieldCount() const { return fields_.size(); }
  double cellSize() const { return cell_; }

 private:
  const GridDistanceField& field(long k) const;
  ompl::base::SpaceInformationPtr si_;
  const TimedValidityChecker* checker_;
  int dim_;
  double cell_;
  double period_;
  mutable std::map<long, std::unique_ptr<GridDistanceField>> fields_;
};

}  // namespace posh::ompl_bridge
