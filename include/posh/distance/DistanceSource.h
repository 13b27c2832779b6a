#pragma once
// The one thing the planning factors need from the world: signed distances from a robot sphere
// centre to the obstacles near it, with gradients. Implemented in the scene layer by SceneDistance
// (exact, FCL, over a DynamicScene) and later by adapters over plain OMPL validity checkers.

#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace posh::distance {

/// Signed distance of a point to one obstacle.
struct ObstacleDistance {
  std::size_t obstacle = 0;  ///< index into the scene's obstacles
  double distance = 0.0;     ///< centre-to-surface [m]; negative inside the obstacle
  /// d(distance)/d(point) (z = 0 in 2D): unit length for exact sources; inside an obstacle it
  /// points out along the shortest way out (the deepest-penetration direction). Sources that
  /// interpolate or difference (grid fields, clearance-only checkers) give their own derivative,
  /// close to unit length.
  Eigen::Vector3d gradient = Eigen::Vector3d::UnitX();
};

/// An obstacle as homotopy classes see it (graph::ClassKeeper): its reference point and the
/// radius of a disc / sphere around it that contains it.
struct ObstacleDisc {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< z = 0 in 2D [m]
  double radius = 0.0;                               ///< bounding radius [m]
};

class DistanceSource {
 public:
  virtual ~DistanceSource() = default;

  /// Every obstacle whose signed distance from p is below `cutoff` [m], evaluated with the
  /// obstacle poses at time t [s]. `out` is cleared first; order is by obstacle index.
  /// Implementations are not required to be thread-safe: one instance per thread.
  virtual void distances(const Eigen::Vector3d& p, double cutoff, double t,
                         std::vector<ObstacleDistance>& out) const = 0;

  /// Smallest signed distance over all obstacles at time t; +infinity if there are none.
  /// `nearest`, if given, receives that obstacle's entry.
  virtual double minDistance(const Eigen::Vector3d& p, double t,
                             ObstacleDistance* nearest = nullptr) const = 0;

  /// Announces the query times [s] of the coming distances() calls, exactly as they will be
  /// passed, and their largest cut-off [m], so that a source whose obstacles move can pose them
  /// and build its broadphase once per time instead of once per query (a planner whose factors
  /// read the obstacles at their own time queries one time per layer and interpolation point).
  /// Must not change any result: queries at other times stay exact. Not thread-safe, like the
  /// queries. Default: nothing to prepare.
  virtual void prepareTimes(const std::vector<double>& /*times*/, double /*cutoff*/) const {}
  /// The same with a promise about where: the coming queries at these times lie in the box
  /// [lower, upper] [m] (a receding horizon's graph), so the source may leave out of its
  /// preparation what is farther than the cut-off from it, and its cost follows the box, not
  /// the scene. Queries outside the box, or with a larger cut-off, stay exact (a slower path).
  /// Default: prepareTimes(times, cutoff).
  virtual void prepareTimesNear(const std::vector<double>& times, double cutoff,
                                const Eigen::Vector3d& /*lower*/,
                                const Eigen::Vector3d& /*upper*/) const {
    prepareTimes(times, cutoff);
  }

  /// The obstacles present at time t [s] as bounding discs around their reference points, in
  /// obstacle index order (`out` is cleared first). False when the source knows no obstacles as
  /// objects (a clearance-only checker, a sampled field, an occupancy map): what needs them
  /// (homotopy classes) is skipped then. Default: false.
  virtual bool obstacleDiscs(double /*t*/, std::vector<ObstacleDisc>& out) const {
    out.clear();
    return false;
  }
  /// The same, only the discs whose reference point lies in the box [lower, upper] [m] (on the
  /// first dimension() axes), still in index order: what class bookkeeping near a receding
  /// horizon's graph needs, at a cost a source may make follow the box instead of the scene.
  /// Default: obstacleDiscs(), then the box filter.
  virtual bool obstacleDiscsNear(double t, const Eigen::Vector3d& lower,
                                 const Eigen::Vector3d& upper,
                                 std::vector<ObstacleDisc>& out) const {
    if (!obstacleDiscs(t, out)) return false;
    const int d = dimension();
    std::size_t kept = 0;
    for (const ObstacleDisc& disc : out) {
      if ((disc.centre.head(d).array() < lower.head(d).array()).any() ||
          (disc.centre.head(d).array() > upper.head(d).array()).any()) {
        continue;
      }
      out[kept++] = disc;
    }
    out.resize(kept);
    return true;
  }

  /// True when obstacle `obstacle` (an index as reported by distances()) never moves, so that a
  /// collision with it is certain, not a prediction's: the best-path search ranks a path that
  /// meets only predicted obstacles above one through a wall (graph::bestPath). Default: false,
  /// for a source that knows no kinds (an app's checker).
  virtual bool isStatic(std::size_t /*obstacle*/) const { return false; }
  /// Whether isStatic() holds for any obstacle (so a point near none is not proven far from
  /// one by a query's cut-off alone). Default: false.
  virtual bool hasStaticObstacles() const { return false; }
  /// Workspace dimension, 2 or 3.
  virtual int dimension() const = 0;
};

}  // namespace posh::distance
