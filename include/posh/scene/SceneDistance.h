#pragma once
// Exact signed distances from a robot sphere centre to the obstacles of a DynamicScene, through
// FCL 0.7 with its defects worked around (DESIGN.md §7):
//  - broadphase: an FCL dynamic AABB tree over the obstacles (AABBs recomputed after every
//    transform change, as setTransform does not refresh them); a custom callback gathers every
//    obstacle within the cut-off instead of stopping at the first penetrating pair;
//  - narrowphase: FCL's exact closed forms for separated sphere-{sphere, box, cylinder, capsule}
//    pairs; penetrating pairs and convex polygons use exact geometric routines, so there is no
//    GJK/EPA tolerance error and no GST_INDEP abort for any shape pair.
// 2D obstacles are extruded along z; results are projected to the plane.
//
// Not thread-safe (it caches the obstacle transforms of the last queried time): one per thread.

#include <memory>

#include "posh/scene/DistanceSource.h"
#include "posh/scene/DynamicScene.h"

namespace posh::scene {

struct SceneDistanceOptions {
  /// Use the FCL broadphase (dynamic AABB tree). Off: every obstacle is tested.
  bool use_broadphase = true;
  /// Obstacle poses: the true motion at the queried time (default, what a simulator knows), or
  /// the constant-velocity prediction from the scene's current time (what a planner may know).
  enum class Poses { True, Predicted } poses = Poses::True;
};

class SceneDistance final : public DistanceSource {
 public:
  /// Keeps a reference to `scene`, which must outlive this object.
  explicit SceneDistance(const DynamicScene& scene, SceneDistanceOptions options = {});
  ~SceneDistance() override;

  void distances(const Eigen::Vector3d& p, double cutoff, double t,
                 std::vector<ObstacleDistance>& out) const override;
  double minDistance(const Eigen::Vector3d& p, double t,
                     ObstacleDistance* nearest = nullptr) const override;
  int dimension() const override;

  const DynamicScene& dynamicScene() const { return scene_; }

 private:
  struct Impl;
  const DynamicScene& scene_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace posh::scene
