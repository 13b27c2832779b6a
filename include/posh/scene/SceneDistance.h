#pragma once
// Exact signed distances from a robot sphere centre to the obstacles of a DynamicScene, through
// FCL 0.7 with its defects worked around (docs/design.md §7):
//  - broadphase: uniform cell grids over the obstacles' bounding balls, the static ones' built
//    once per cut-off class, the moving ones' at the cached poses
//    (SceneDistanceOptions::use_grid, the default for finite cut-offs from 8 obstacles up), else
//    an FCL dynamic AABB tree over the obstacles (AABBs recomputed after every transform change,
//    as setTransform does not refresh them) with a custom callback that gathers every obstacle
//    within the cut-off instead of stopping at the first penetrating pair. The tree is used only
//    for scenes with many obstacles (SceneDistanceOptions::broadphase_min_obstacles); below
//    that a linear scan with bounding-ball rejection is faster;
//  - narrowphase: exact closed-form point-to-shape geometry (box, disc/sphere, cylinder, capsule,
//    convex polygon), separated and penetrating, so there is no GJK/EPA tolerance error and no
//    GST_INDEP abort for any shape pair; optionally FCL's own closed forms for the separated
//    sphere-{sphere, box, cylinder, capsule} pairs (SceneDistanceOptions::narrowphase).
// 2D obstacles are extruded along z; results are projected to the plane (the z component of a
// query point is ignored, gradients have z = 0 exactly).
//
// Not thread-safe (it caches the obstacle transforms of the last queried time): one per thread.

#include <memory>

#include "posh/distance/DistanceSource.h"
#include "posh/scene/DynamicScene.h"

namespace posh::scene {

using distance::DistanceSource;
using distance::ObstacleDistance;

struct SceneDistanceOptions {
  /// Use uniform cell grids over the obstacles' bounding balls (the static obstacles' once per
  /// cut-off class, the moving ones' rebuilt lazily when the poses change, see
  /// broadphase_refresh_after) for distances() with a finite cut-off; it takes
  /// precedence over the AABB tree. A query then tests only its cell's obstacles (exact: results
  /// are identical to the scan). The grid is the fastest of the three on the forest scenes and
  /// at 200 obstacles; measure with `build/perf_distance --benchmark_filter=distances/`.
  bool use_grid = true;
  /// With use_grid, use the grid only for scenes with at least this many obstacles.
  int grid_min_obstacles = 8;
  /// Use the FCL broadphase (dynamic AABB tree). Off: every obstacle is tested.
  bool use_broadphase = true;
  /// With use_broadphase, build and use the tree only for scenes with at least this many
  /// obstacles; below it every obstacle is tested (exact either way: results are identical).
  /// A tree query has a fixed traversal overhead while the brute-force scan costs a bounding-ball
  /// rejection per obstacle, so the scan wins for small scenes; where they cross depends on the
  /// machine (perf/distance.cpp, distances/*/static, compares them). 0: always use the tree
  /// when use_broadphase is set.
  int broadphase_min_obstacles = 128;
  /// Obstacle poses: the true motion at the queried time (default, what a simulator knows), or
  /// the constant-velocity prediction from the scene's current time (what a planner may know).
  enum class Poses { True, Predicted } poses = Poses::True;
  /// Predicted poses: the velocity of each moving obstacle is the least-squares fit over the
  /// positions observed in the last history_window seconds (observedMotion()), not the velocity
  /// observed now [s]. 0: the velocity observed now (DynamicScene::predictedPosition).
  double history_window = 0.0;
  /// Point-to-obstacle routine. Exact (default): closed-form geometry of our own for every shape,
  /// separated or penetrating (measured fastest, see perf/distance.cpp). FclClosedForm: FCL's
  /// fcl::distance with a tiny probe sphere for the separated sphere-{sphere, box, cylinder,
  /// capsule} pairs (FCL's own closed forms), the exact routines for everything else. Both agree
  /// to rounding; the FCL path exists to cross-check and benchmark FCL.
  enum class Narrowphase { Exact, FclClosedForm } narrowphase = Narrowphase::Exact;
  /// With moving obstacles: after the query time changes, the broadphase tree is refitted (and
  /// the moving obstacles' grid rebuilt) only once this many queries have been made at the new
  /// time; until then those queries test every (moving) obstacle (exact either way: results are
  /// identical). Refitting costs about 0.5 us of CPU per moving obstacle, as much as a hundred
  /// brute-force queries
  /// (perf_distance: distances/synthetic_forest_200/moving/broadphase_refit/exact minus
  /// .../moving/brute/exact, 114 us per refit of 200 obstacles, against 0.95 us per
  /// .../static/brute/exact query; Release build, 2 shared cores), so alternating query times
  /// (predicted poses, one time per factor layer) would otherwise pay it on every query. 0: refit
  /// at once.
  int broadphase_refresh_after = 64;
  /// prepareTimes(): consecutive prepared times within this span [s] share one broadphase grid
  /// over the obstacles swept through them. Longer spans build fewer grids but list more
  /// obstacles per cell (an obstacle at 1 m/s sweeps 0.5 m in the default span).
  double frame_group_span = 0.5;
};

/// What a predictor that has watched obstacle i up to scene.time() knows of its motion: its last
/// observed position `anchor` at `anchor_time` [s] and a constant velocity [m/s].
struct ObservedMotion {
  Vec3 anchor = Vec3::Zero();
  double anchor_time = 0.0;
  Vec3 velocity = Vec3::Zero();
  /// The constant-velocity prediction for time t [s].
  Vec3 at(double t) const { return anchor + velocity * (t - anchor_time); }
};

/// Obstacle i's observed motion at scene.time(), from the past and present only. The velocity
/// is the least-squares slope of position against time over the observations in
/// [time() - window, time()]: a recorded track's samples, or for computed motions the true
/// positions every control period (horizon.dt) back from now, as a robot observing at its own
/// step rate would have seen them. The anchor is the latest observation (now; for a track its
/// last sample at or before now). With window <= 0 or fewer than two observations in it, the
/// result is DynamicScene::predictedPosition's (the velocity observed now). Throws
/// std::out_of_range for i >= obstacleCount().
ObservedMotion observedMotion(const DynamicScene& scene, std::size_t i, double window);

class SceneDistance final : public DistanceSource {
 public:
  /// Keeps a reference to `scene`, which must outlive this object. Throws std::invalid_argument
  /// if an obstacle's shape kind does not match the workspace dimension or a polygon has fewer
  /// than 3 vertices or a zero-length edge.
  explicit SceneDistance(const DynamicScene& scene, SceneDistanceOptions options = {});
  ~SceneDistance() override;

  void distances(const Eigen::Vector3d& p, double cutoff, double t,
                 std::vector<ObstacleDistance>& out) const override;
  /// With the exact narrowphase a scan in index order that makes a moving obstacle's pose at t
  /// only when its reachable region (true poses) could hold a nearer point, and moves no cached
  /// pose; with FCL's, the cached poses of time t.
  double minDistance(const Eigen::Vector3d& p, double t,
                     ObstacleDistance* nearest = nullptr) const override;
  int dimension() const override;
  /// The scene's static obstacles and its occupancy map (index obstacles.size()).
  bool isStatic(std::size_t obstacle) const override;
  bool hasStaticObstacles() const override;
  /// The present obstacles' reference points at time t (true poses: at the scene's current
  /// time the prediction is the same) with their shapes' bounding radii; false for a scene with
  /// an occupancy map, whose walls have no centre.
  bool obstacleDiscs(double t, std::vector<distance::ObstacleDisc>& out) const override;
  /// The same near a box: only the obstacles whose reachable region (SceneDistance builds one
  /// per obstacle from its motion, over all time) meets the box have their positions made, so
  /// the cost follows the obstacles near the box, not the scene's.
  bool obstacleDiscsNear(double t, const Eigen::Vector3d& lower, const Eigen::Vector3d& upper,
                         std::vector<distance::ObstacleDisc>& out) const override;
  /// Poses every obstacle at each of `times` (true or predicted, as the options say) and builds
  /// one broadphase grid per group of nearby times (SceneDistanceOptions::frame_group_span) over
  /// the obstacles swept through the group. Queries at exactly one of these times then cost what
  /// a query at a frozen time costs; other times use the single-time cache. Predicted frames
  /// belong to the scene time they were made at and are ignored once it moves. Results are
  /// bit-identical either way. Calling it again with the same times (and scene time) is free.
  void prepareTimes(const std::vector<double>& times, double cutoff) const override;
  /// Only the obstacles that come within the cut-off of the box at one of the times enter the
  /// prepared grids, and only they are posed: the candidates come from each obstacle's
  /// reachable region (static obstacles through a cell grid, moving ones by the box of their
  /// motion, or of their constant-velocity prediction over the times), so the cost follows the
  /// obstacles near the box, not the scene's.
  void prepareTimesNear(const std::vector<double>& times, double cutoff,
                        const Eigen::Vector3d& lower, const Eigen::Vector3d& upper) const override;

  const DynamicScene& dynamicScene() const { return scene_; }

 private:
  struct Impl;
  const DynamicScene& scene_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace posh::scene
