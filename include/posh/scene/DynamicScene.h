#pragma once
// A scene in motion: a current time, the true motion of every obstacle at any time, and a
// constant-velocity prediction from the obstacles' state at the current time (docs/design.md §5,
// §8).
//
// Determinism: the same Scene (including its seed) and the same run index give the same motion,
// bit for bit, whatever else happens in the process. Each obstacle draws from its own generator
// seeded from (scene seed, run index, obstacle index).
//
// Thread-safety: const member functions may be called concurrently (random-acceleration
// trajectories are precomputed; extending them past the precomputed span is guarded). advance()
// is not thread-safe.

#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "posh/scene/Scene.h"

namespace posh::scene {

/// World pose of an obstacle: p_world = translation + rotation * p_obstacle.
struct ObstaclePose {
  Vec3 translation = Vec3::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
};

class DynamicScene {
 public:
  /// @param run_index mixed into the obstacle randomness (Monte-Carlo run r).
  explicit DynamicScene(std::shared_ptr<const Scene> scene, std::uint64_t run_index = 0);

  const Scene& scene() const { return *scene_; }
  std::shared_ptr<const Scene> scenePtr() const { return scene_; }
  std::uint64_t runIndex() const { return run_index_; }
  std::size_t obstacleCount() const { return scene_->obstacles.size(); }

  /// Current time [s], starts at 0.
  double time() const { return time_; }
  /// Moves the current time forward by dt > 0 [s]; throws std::invalid_argument otherwise.
  void advance(double dt);
  /// Sets the current time back to 0.
  void reset() { time_ = 0.0; }

  /// True reference-point position / velocity of obstacle i at time t >= 0 [s].
  /// Throws std::invalid_argument for t < 0 or non-finite t, std::out_of_range for i >=
  /// obstacleCount() and for random-acceleration obstacles at t beyond 2^22 steps of horizon.dt.
  /// Random-acceleration obstacles: piecewise-constant velocity over steps of horizon.dt,
  /// reflected off the workspace bounds; states up to 2x horizon.duration are precomputed.
  Vec3 position(std::size_t i, double t) const;
  Vec3 velocity(std::size_t i, double t) const;
  /// True pose of obstacle i at time t.
  ObstaclePose pose(std::size_t i, double t) const;

  /// Constant-velocity prediction of obstacle i's reference point for time t, from its true
  /// position and velocity at the current time().
  /// Tracks (MotionKind::Track) predict from their samples at or before time() only.
  Vec3 predictedPosition(std::size_t i, double t) const;
  ObstaclePose predictedPose(std::size_t i, double t) const;

  /// Whether obstacle i exists at time t (its presence interval, MotionSpec::presentAt).
  bool present(std::size_t i, double t) const;
  /// Whether a predictor at time() expects obstacle i at time t: it knows only whether the
  /// obstacle is there now.
  bool predictedPresent(std::size_t i, double t) const;

 private:
  struct Impl;
  std::shared_ptr<const Scene> scene_;
  std::uint64_t run_index_ = 0;
  double time_ = 0.0;
  std::shared_ptr<Impl> impl_;  // motion state (random-acceleration trajectories, ...)
};

}  // namespace posh::scene
