#pragma once
// The OMPL face of a DynamicScene: a RealVectorStateSpace over the workspace, a time-aware
// validity checker with exact clearance, and a motion validator for moving obstacles.
//
//   auto scene = std::make_shared<posh::scene::DynamicScene>(loaded);
//   ompl::base::SpaceInformationPtr si = posh::ompl_bridge::makeSpaceInformation(scene);
//   ompl::geometric::SimpleSetup ss(si);  // then set start/goal from the scene, solve ...
//
// The checker evaluates the scene at its current time(); an app that advances the scene and
// calls solve() again plans against the moved obstacles.

#include <cstddef>
#include <functional>
#include <memory>
#include <mutex>
#include <vector>

#include <ompl/base/MotionValidator.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>

#include "posh/scene/DynamicScene.h"
#include "posh/scene/SceneDistance.h"

namespace posh::ompl_bridge {

/// A RealVectorStateSpace of the scene's dimension with bounds = the workspace.
std::shared_ptr<ompl::base::RealVectorStateSpace> makeStateSpace(const scene::Scene& scene);

/// State space + SceneValidityChecker + SceneMotionValidator, set up. The scene is shared.
ompl::base::SpaceInformationPtr makeSpaceInformation(std::shared_ptr<scene::DynamicScene> scene);

/// Position of a RealVectorStateSpace state (z = 0 for 2D).
scene::Vec3 toPosition(const ompl::base::State* state, int dimension);
/// Writes p into a RealVectorStateSpace state of the given dimension.
void fromPosition(const scene::Vec3& p, int dimension, ompl::base::State* state);

/// Largest speed any obstacle of the scene can have [m/s] (0 for a static scene).
double maxObstacleSpeed(const scene::Scene& scene);

/// Validity of a robot centre against a DynamicScene: inside the workspace bounds and at least
/// the robot radius away from every obstacle surface. clearance() = min signed distance − radius
/// (EXACT). Thread-safe: concurrent calls are serialised around one SceneDistance.
class SceneValidityChecker : public ompl::base::StateValidityChecker {
 public:
  SceneValidityChecker(const ompl::base::SpaceInformationPtr& si,
                       std::shared_ptr<const scene::DynamicScene> scene);

  bool isValid(const ompl::base::State* state) const override;
  bool isValid(const ompl::base::State* state, double& dist) const override;
  double clearance(const ompl::base::State* state) const override;

  /// Validity / clearance [m] of position p at an explicit time t [s].
  bool isValidAt(const scene::Vec3& p, double t) const;
  double clearanceAt(const scene::Vec3& p, double t) const;

  const scene::DynamicScene& dynamicScene() const { return *scene_; }
  /// Lipschitz constant of clearanceAt() in the position: 1 for distances to shapes; sqrt(2)
  /// with an occupancy map, whose distance is bilinear in cell samples of a distance function.
  /// Every walk that skips samples on a clearance bound (the motion validator, path checks)
  /// takes it from here.
  double clearanceLipschitz() const { return lipschitz_; }
  /// The distance source behind the checker (exact FCL distances and gradients).
  const scene::SceneDistance& distance() const { return distance_; }
  /// Lock held while using distance() from several threads.
  std::mutex& mutex() const { return mutex_; }

 private:
  std::shared_ptr<const scene::DynamicScene> scene_;
  int dimension_;
  scene::SceneDistance distance_;
  double lipschitz_;
  mutable std::mutex mutex_;
};

/// Checks a straight segment against obstacles that move while the robot traverses it: the
/// robot starts at s1 at the scene's current time and moves to s2 at its maximum speed.
/// Continuous check by conservative advancement: from a sample with clearance c the next sample
/// is c / (L v_robot + v_obstacle_max) later in time (L the checker's clearanceLipschitz()), so no
/// collision deeper than `tolerance` between samples can be missed.
class SceneMotionValidator : public ompl::base::MotionValidator {
 public:
  /// @param tolerance smallest time-step floor expressed in metres of closing motion [m].
  SceneMotionValidator(const ompl::base::SpaceInformationPtr& si,
                       std::shared_ptr<const SceneValidityChecker> checker,
                       double tolerance = 1e-3);

  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2) const override;
  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2,
                   std::pair<ompl::base::State*, double>& lastValid) const override;

  /// The same check on positions, starting at time t0 [s]; returns the fraction of the segment
  /// that is valid (1 when all of it is).
  double validFraction(const scene::Vec3& a, const scene::Vec3& b, double t0) const;

  /// The number of leading segments of the polyline `points` that this validator accepts, each
  /// segment i taken as checkMotion(points[i], points[i + 1]) takes it (the robot leaves
  /// points[i] at time t0 [s] at its maximum speed), so n - 1 when all of them are valid (0 for
  /// fewer than two points). Cheaper than one checkMotion per segment on a dense path: every
  /// distance query certifies a ball of position and time (clearance is Lipschitz in the
  /// position, obstacles move at most at the scene's top speed), and the walk along the polyline
  /// queries again only where it leaves the last ball, across segment ends. A segment is
  /// certified only if every point of its motion keeps at least half the tolerance of clearance;
  /// where the clearance comes below the tolerance, the segment goes through validFraction()
  /// itself (the same samples as checkMotion). So a certified segment is one checkMotion accepts,
  /// and the first segment not counted is one it may reject: the caller checks it with
  /// checkMotion. Stops early (returning the segments certified so far) when `stop` returns true;
  /// it is polled before each segment.
  std::size_t validSegments(const std::vector<scene::Vec3>& points, double t0,
                            const std::function<bool()>& stop = {}) const;
  /// The same for a timed polyline: segment i is traversed from times[i] to times[i + 1] [s]
  /// (the scene's clock) at its own constant speed, as a timed plan executes it.
  /// @throws std::invalid_argument unless there is one time per point.
  std::size_t validSegmentsAt(const std::vector<scene::Vec3>& points,
                              const std::vector<double>& times,
                              const std::function<bool()>& stop = {}) const;
  /// validFraction() of the motion from a at time ta to b at time tb [s].
  double validFractionAt(const scene::Vec3& a, double ta, const scene::Vec3& b, double tb) const;
  /// The time [s] checkMotion starts a motion at: the scene's current time.
  double sceneTime() const { return checker_->dynamicScene().time(); }

 private:
  // One segment's motion: its start time [s], duration [s] and the fastest its clearance can
  // fall [m/s] (the robot's speed along it through a Lipschitz field, plus the obstacles').
  struct Timing {
    double start, duration, closing;
  };
  Timing timing(const scene::Vec3& a, const scene::Vec3& b, double ta, double tb) const;
  double fraction(const scene::Vec3& a, const scene::Vec3& b, double t0, double duration,
                  double closing) const;
  std::size_t certifiedSegments(const std::vector<scene::Vec3>& points,
                                const std::function<Timing(std::size_t)>& segment_timing,
                                const std::function<bool()>& stop) const;
  std::shared_ptr<const SceneValidityChecker> checker_;
  double tolerance_;
  double robot_speed_;
  double obstacle_speed_;
  double lipschitz_;  // the checker's clearanceLipschitz()
  // Along a motion the clearance falls at most this fast [m/s]: the robot moves at its top speed
  // through a field of Lipschitz constant lipschitz_, the obstacles approach at theirs.
  double closing_speed_;
};

}  // namespace posh::ompl_bridge
