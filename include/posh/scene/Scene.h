#pragma once
// The static description of a planning scene, as read from a YAML file (docs/design.md §8).
// Plain data: no behaviour beyond small derived quantities. Units: metres, seconds, radians.
// Positions are always 3-vectors; in a 2D scene (dimension 2) the z component is 0.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace posh::scene {

using Vec3 = Eigen::Vector3d;

class OccupancyMap;  // posh/scene/OccupancyMap.h

/// Obstacle shapes. Circle, Box2D and Polygon live in 2D scenes; the rest in 3D scenes.
enum class ShapeKind { Circle, Box2D, Polygon, Sphere, Box3D, Cylinder, Capsule };

/// Returns the YAML spelling of a shape kind ("circle", "box", "polygon", "sphere", ...).
const char* toString(ShapeKind kind);

/// Geometry of an obstacle in its own frame, centred on its reference point.
struct Shape {
  ShapeKind kind = ShapeKind::Circle;
  double radius = 0.0;       ///< circle, sphere, cylinder, capsule [m]
  Vec3 size = Vec3::Zero();  ///< box full side lengths [m]; Box2D uses x, y (z = 0)
  double length = 0.0;       ///< cylinder / capsule length along the local z axis [m]
  /// Polygon vertices relative to the reference point (the vertex centroid), counter-clockwise,
  /// convex, in the obstacle frame (which for a polygon equals the world frame at t = 0).
  std::vector<Eigen::Vector2d> vertices;

  /// Radius of the smallest origin-centred sphere (disc in 2D) containing the shape [m].
  double boundingRadius() const;
};

enum class MotionKind { Static, Bounce, RandomAcceleration, Waypoints, Track };
const char* toString(MotionKind kind);

/// How an obstacle's reference point moves. Orientation never changes.
struct MotionSpec {
  MotionKind kind = MotionKind::Static;
  // bounce: the reference point moves at `velocity` [m/s]; a component reverses when the point
  // reaches that component's lower/upper limit [m].
  Vec3 velocity = Vec3::Zero();
  Vec3 lower = Vec3::Zero();
  Vec3 upper = Vec3::Zero();
  // random_acceleration: every horizon dt a random acceleration of norm <= max_acceleration
  // [m/s^2] is drawn from the scene's seeded generator; speed is clipped to max_speed [m/s];
  // the point reflects off the workspace bounds.
  Vec3 initial_velocity = Vec3::Zero();
  double max_acceleration = 0.0;
  double max_speed = 0.0;
  // waypoints: travels at `speed` [m/s] from the initial position through `points` in order and
  // back to the initial position, looping.
  std::vector<Vec3> points;
  double speed = 0.0;
  // track: recorded positions `points` at strictly increasing `times` [s] (at least two),
  // linear in between; the position holds at the first / last sample outside them.
  std::vector<double> times;
  // Presence interval [s]: the obstacle exists only for present_from <= t <= present_until
  // (planners, checker, collision metrics and pictures ignore it otherwise). A track defaults
  // to [times.front(), times.back()]; other motions exist always.
  double present_from = -std::numeric_limits<double>::infinity();
  double present_until = std::numeric_limits<double>::infinity();

  bool presentAt(double t) const { return t >= present_from && t <= present_until; }
};

struct Obstacle {
  std::string name;
  Shape shape;
  Vec3 center = Vec3::Zero();                              ///< reference point at t = 0 [m]
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< obstacle frame -> world, constant
  MotionSpec motion;
  int line = 0;  ///< line of the obstacle's entry in the scene file (1-based, 0 if unknown)

  bool isMoving() const { return motion.kind != MotionKind::Static; }
};

struct Workspace {
  int dimension = 2;          ///< 2 or 3
  Vec3 lower = Vec3::Zero();  ///< [m]
  Vec3 upper = Vec3::Zero();  ///< [m]

  bool contains(const Vec3& p) const;
};

struct Robot {
  double radius = 0.5;     ///< disc / sphere radius [m]
  double max_speed = 3.0;  ///< [m/s]
};

struct Horizon {
  double duration = 0.0;  ///< [s]
  double dt = 0.5;        ///< control period = time between support states [s]
  /// Number of layers N = duration / dt (the loader guarantees dt divides duration).
  int layers() const;
};

struct Noise {
  double execution = 0.0;     ///< std dev of the executed position [m]
  double localization = 0.0;  ///< std dev of the measured position [m]
};

struct Scene {
  std::string name;
  std::string source_file;  ///< path it was loaded from, empty if built in code
  Workspace workspace;
  Robot robot;
  Vec3 start = Vec3::Zero();
  Vec3 goal = Vec3::Zero();
  Horizon horizon;
  Noise noise;
  std::uint64_t seed = 0;  ///< obstacle randomness; the run index is mixed in
  std::vector<Obstacle> obstacles;
  /// Static occupancy-grid map under the obstacles (2D only), or null.
  std::shared_ptr<const OccupancyMap> map;

  int dimension() const { return workspace.dimension; }
  std::size_t movingObstacleCount() const;
};

/// One-line human summary, e.g. "narrow_passage: 2D, 6 obstacles (5 static, 1 moving),
/// 30 layers, dt 0.5 s, start (2, 12) goal (22, 12)".
std::string describe(const Scene& scene);

}  // namespace posh::scene
