// SceneDistance: exact signed distances and gradients from a robot sphere centre to the
// obstacles of a DynamicScene, with FCL 0.7's broadphase and its defects worked around
// (docs/design.md §7).
//
// Why the pieces are as they are:
//  - FCL's signed distance (libccd GJK/EPA) is inexact (0.14 m errors at the default tolerance)
//    and slow when penetrating; GST_INDEP aborts the process for several penetrating pairs. The
//    robot is a sphere, so d(p) is a point-to-shape distance, which has exact closed forms for all
//    our shapes (DistanceGeometry.h). They are also the fastest option we measured.
//  - FCL's broadphase signed-distance query stops at the first penetrating pair (FCL issue 403),
//    so we only use the tree's AABB-overlap traversal (collide with a query object) and gather
//    every overlapping obstacle in our own callback; the exact routine then filters by cut-off.
//  - CollisionObject::computeAABB() uses the bounding sphere of the local AABB whenever the
//    rotation is not the identity: for a rotated 2D obstacle extruded to +-1 km along z, the AABB
//    would become +-1 km in x and y too and the tree would return every obstacle. We therefore
//    set each object's world AABB ourselves, exactly (tight), after every transform change, and
//    then call manager.update() (setTransform alone refreshes nothing). The 2D AABBs are thin in z
//    (kAabbHalfHeight2D) because FCL's tree builder splits along the longest extent.
//  - Re-inserting moved leaves costs ~0.2 us per moving obstacle, while the exact routines cost
//    15-50 ns per obstacle and a bounding-ball test rejects far ones in ~2 ns. So after a time
//    change the tree is refitted lazily (options.broadphase_refresh_after), and minDistance scans
//    linearly up to kMinDistanceTreeAbove obstacles. Every path is exact, so results never
//    depend on which one ran (tests/distance checks bit equality).

#include "posh/scene/SceneDistance.h"

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <tuple>
#include <utility>

#include "CellGrid.h"
#include "DistanceGeometry.h"
#include "posh/scene/OccupancyMap.h"
#include "posh/scene/Track.h"

namespace posh::scene {

namespace {

// Half height of the z extrusion of 2D obstacles [m]. Only the FCL objects see it (their AABBs
// and the optional FCL narrowphase); the exact 2D routines work in the plane. 1 km is far above
// any cut-off, so a probe in the z = 0 plane never sees the caps.
constexpr double kExtrusionHalfHeight = 1.0e3;

// Radius of the probe sphere for the optional FCL narrowphase [m]. FCL needs a sphere, not a
// point; the distance to its centre is FCL's distance + this radius. Points closer than this to
// a surface fall back to the exact routines.
constexpr double kProbeRadius = 1.0e-6;

// Half height of the broadphase AABBs of 2D obstacles [m]. Not the extrusion height: FCL's tree
// builder splits along the longest extent, and a 2 km z extent shared by every obstacle made the
// 2D tree spatially useless (measured: 200 obstacles, 1.7 us per query). Every 2D query box is
// centred on z = 0, so any z range containing 0 keeps the overlap test exact in x and y.
constexpr double kAabbHalfHeight2D = 1.0;

// Extra half width of the broadphase query box [m], so that rounding in the AABBs never drops
// an obstacle whose exact distance is just below the cut-off.
constexpr double kQueryMargin = 1.0e-6;

// The largest cut-off the cell grids are built for [m] (a larger cut-off, e.g. infinity, scans
// every obstacle instead). Cell sizes and budgets: CellGrid.h.
constexpr double kGridMaxCutoff = 50.0;

// The unprepared path's grids over the static obstacles: one per cut-off class, the first for
// cut-offs up to kStaticGridFirstCutoff [m], each next for twice that (the last up to
// kGridMaxCutoff).
constexpr int kStaticGridLevels = 8;
constexpr double kStaticGridFirstCutoff = 0.5;

// Smallest cell edge of the reach index's grid over the static obstacles [m]: a receding
// horizon's box (tens of metres) then spans tens of cells, not thousands.
constexpr double kReachCell = 2.0;

// First query radius of minDistance's growing-radius broadphase search [m]; grows x4.
constexpr double kMinDistanceInitialRadius = 2.0;

// minDistance uses the tree only above this many obstacles: a linear scan with bounding-ball
// pruning against the best so far was measured as fast as the growing-radius tree search at 200
// obstacles and faster below (perf/distance.cpp, minDistance/*).
constexpr std::size_t kMinDistanceTreeAbove = 200;

// A CollisionObject whose world AABB we can set exactly (aabb is a protected member in FCL 0.7).
class BroadphaseObject : public fcl::CollisionObjectd {
 public:
  explicit BroadphaseObject(const std::shared_ptr<fcl::CollisionGeometryd>& geometry)
      : fcl::CollisionObjectd(geometry) {}
  void setWorldAABB(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    aabb.min_ = lo;
    aabb.max_ = hi;
  }
};

// Broadphase callback: collect the index of every tree object whose AABB overlaps the query.
// `cdata` is the candidate vector, reserved to the obstacle count, so push_back never allocates.
bool gatherCandidate(fcl::CollisionObjectd* tree_object, fcl::CollisionObjectd* /*query*/,
                     void* cdata) {
  auto* candidates = static_cast<std::vector<std::size_t>*>(cdata);
  candidates->push_back(
      static_cast<std::size_t>(reinterpret_cast<std::uintptr_t>(tree_object->getUserData())));
  return false;  // never "done": we want all of them
}

// Least-squares slope of positions p_k against times t_k (at least two distinct times).
Vec3 fittedSlope(const std::vector<double>& t, const std::vector<Vec3>& p) {
  const double n = static_cast<double>(t.size());
  double t_mean = 0.0;
  Vec3 p_mean = Vec3::Zero();
  for (std::size_t k = 0; k < t.size(); ++k) {
    t_mean += t[k];
    p_mean += p[k];
  }
  t_mean /= n;
  p_mean /= n;
  double stt = 0.0;
  Vec3 stp = Vec3::Zero();
  for (std::size_t k = 0; k < t.size(); ++k) {
    stt += (t[k] - t_mean) * (t[k] - t_mean);
    stp += (t[k] - t_mean) * (p[k] - p_mean);
  }
  return stt > 0.0 ? Vec3(stp / stt) : Vec3(Vec3::Zero());
}

}  // namespace

ObservedMotion observedMotion(const DynamicScene& scene, std::size_t i, double window) {
  const MotionSpec& motion = scene.scene().obstacles.at(i).motion;
  const double now = scene.time();
  ObservedMotion m;
  // Observations in [now - window, now], oldest first.
  thread_local std::vector<double> times;
  thread_local std::vector<Vec3> points;
  times.clear();
  points.clear();
  if (motion.kind == MotionKind::Track) {
    if (motion.times.empty()) return m;
    if (!(now >= motion.times.front())) {  // not seen yet: its first sample, standing still
      m.anchor = motion.points.front();
      m.anchor_time = now;
      return m;
    }
    std::size_t last = 0;
    while (last + 1 < motion.times.size() && motion.times[last + 1] <= now) ++last;
    m.anchor = motion.points[last];
    m.anchor_time = motion.times[last];
    m.velocity = trackObservedVelocity(motion, now);
    if (!(window > 0.0)) return m;
    for (std::size_t k = 0; k <= last; ++k) {
      if (motion.times[k] >= now - window) {
        times.push_back(motion.times[k]);
        points.push_back(motion.points[k]);
      }
    }
  } else {
    m.anchor = scene.position(i, now);
    m.anchor_time = now;
    m.velocity = scene.velocity(i, now);
    const double period = scene.scene().horizon.dt;
    if (!(window > 0.0) || !(period > 0.0)) return m;
    const int back = static_cast<int>(std::floor(window / period + 1e-9));
    for (int k = back; k >= 0; --k) {
      const double t = now - k * period;
      if (t < 0.0 || !scene.present(i, t)) continue;
      times.push_back(t);
      points.push_back(scene.position(i, t));
    }
  }
  if (times.size() >= 2) m.velocity = fittedSlope(times, points);
  return m;
}

struct SceneDistance::Impl {
  // One obstacle: its geometry for the exact routines, its FCL object, and its pose at the
  // cached time.
  struct Body {
    ShapeKind kind = ShapeKind::Circle;
    double radius = 0.0;                             // circle, sphere, cylinder, capsule [m]
    double half_length = 0.0;                        // cylinder, capsule [m]
    Eigen::Vector3d half = Eigen::Vector3d::Zero();  // box half extents [m]
    int edge_begin = 0, edge_count = 0;              // polygon edges in `edges`
    double bound = 0.0;  // radius of a ball about the reference point containing the shape [m]
    bool moving = false;
    bool absent = false;  // outside its presence interval at the cached time: never reported
    bool fcl_closed_form = false;  // FCL has a closed-form sphere-vs-this distance
    Eigen::Vector3d center = Eigen::Vector3d::Zero();  // world position of the reference point
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // obstacle frame -> world
    std::shared_ptr<fcl::CollisionGeometryd> geometry;
    std::unique_ptr<BroadphaseObject> object;
  };

  int dim = 2;
  SceneDistanceOptions options;
  std::vector<Body> bodies;
  std::vector<detail::PolygonEdge> edges;
  // The scene's occupancy map (static, 2D), reported as obstacle index bodies.size().
  std::shared_ptr<const OccupancyMap> map;
  std::vector<fcl::CollisionObjectd*> moving_objects;
  std::unique_ptr<fcl::DynamicAABBTreeCollisionManagerd> manager;  // destroyed before bodies
  std::unique_ptr<BroadphaseObject> query;
  std::shared_ptr<fcl::Sphered> probe;  // optional FCL narrowphase
  std::vector<std::size_t> candidates;  // reused per query
  // Cache key: the last time the moving obstacles were placed at (NaN: never), and for predicted
  // poses the scene time the prediction was made from.
  double cached_t = std::numeric_limits<double>::quiet_NaN();
  double cached_scene_time = std::numeric_limits<double>::quiet_NaN();
  bool tree_stale = false;  // moving objects' AABBs changed since the last tree refit
  int queries_since_move = 0;

  // Uniform cell grids for the unprepared distances(): cell k lists (ascending) every obstacle
  // whose bounding ball, inflated by `cutoff`, overlaps the cell. The static obstacles' grids are
  // built once per cut-off class (they never move); the moving ones' at the cached poses, with a
  // cell budget that follows their count, so that a new query time costs what the moving obstacles
  // cost, not the scene's extent (a long route's static obstacles made the one grid over all of
  // them 2^16 cells wide, rebuilt at every time). Items index reach.static_ids / moving_ids.
  struct Grid {
    bool enabled = false;  // options and obstacle count allow it
    bool valid = false;    // built for the current poses
    int queries_since_move = 0;
    double cutoff = 0.0;  // built for query cut-offs up to this [m]
    bool broken = false;  // no grid at the moving obstacles' extent: they are scanned
    detail::CellGrid cells;
    std::vector<Eigen::Vector3d> lo, hi;  // the inflated balls' boxes (scratch of buildCells)
  } grid;
  // One static grid per cut-off class (kStaticGridLevels), so that the few wide queries of a
  // space-time search's large blocks do not leave the narrow ones scanning long cell lists.
  struct StaticGrid {
    bool valid = false;
    detail::CellGrid cells;
  };
  std::array<StaticGrid, kStaticGridLevels> static_grids;

  // Prepared query times (prepareTimes): every obstacle's centre at each time (rotations never
  // change with time), and one grid per group of consecutive times over the obstacles' inflated
  // bounding balls swept through the group. A query finds its time through an open-addressing
  // table on the time's bits, so the lookup costs a few ns and the LM loop allocates nothing.
  struct Frames {
    bool active = false;
    double scene_time = std::numeric_limits<double>::quiet_NaN();  // predicted: made at
    double cutoff = -1.0;       // the grids were built for cut-offs up to this [m]; < 0: none
    std::vector<double> times;  // sorted, distinct
    std::vector<Eigen::Vector3d> centers;  // times x included bodies, time-major
    std::vector<char> absent;              // the same: outside the presence interval
    std::vector<int> group;                // per time: index into grids
    std::vector<detail::CellGrid> grids;   // only the first `groups` are current
    int groups = 0;
    std::vector<std::uint64_t> slot_key;  // hash table: time bits -> time index
    std::vector<int> slot_time;           // -1: empty slot
    int shift = 64;
    // Scratch of prepareTimes.
    std::vector<double> request;
    std::vector<Eigen::Vector3d> lo, hi, now_p, now_v;  // now_*: per posed body
    std::vector<char> linear;  // per posed body, predicted: extrapolated from the kinematics now
    std::vector<std::size_t> posed, keep;       // the bodies posed; which of them are included
    std::vector<Eigen::Vector3d> pose_scratch;  // times x posed
    std::vector<char> absent_scratch;
    // prepareTimesNear: the box the queries were promised to lie in, the cut-off the bodies
    // were chosen for, and the bodies in the grids and in `centers` (ascending; every body
    // without a box).
    bool region = false;
    Eigen::Vector3d region_lo = Eigen::Vector3d::Zero(), region_hi = Eigen::Vector3d::Zero();
    double include_cutoff = 0.0;
    std::vector<std::size_t> included;
  } frames;

  // Where each body's reference point can be under its true motion, at any time (buildReach):
  // what lets prepareTimesNear, minDistance and obstacleDiscsNear leave far obstacles unposed.
  struct Reach {
    std::vector<Eigen::Vector3d> lo, hi;  // per body [m]
    detail::CellGrid statics;             // the static bodies' balls; items index static_ids
    bool statics_valid = false;           // else the static bodies are tested one by one
    std::vector<std::size_t> static_ids;  // ascending
    std::vector<std::size_t> moving_ids;  // ascending; also static bodies without a finite box
    std::vector<std::size_t> moving_seq;  // 0, 1, ... moving_ids.size() - 1
    std::vector<unsigned> stamp;          // per body: the query that last listed it
    unsigned epoch = 0;
    std::vector<std::size_t> scratch;  // obstacleDiscsNear's bodies
  } reach;

  // Predicted poses with a history window: each moving obstacle's observed motion, fitted once
  // per scene time (observedMotion()).
  std::vector<ObservedMotion> observed;
  double observed_scene_time = std::numeric_limits<double>::quiet_NaN();

  ~Impl() { manager.reset(); }

  bool fitted() const {
    return options.poses == SceneDistanceOptions::Poses::Predicted && options.history_window > 0.0;
  }

  // Where a predictor at the scene's current time expects obstacle i's reference point at t.
  Eigen::Vector3d predictedCentre(const DynamicScene& scene, std::size_t i, double t) {
    if (!fitted()) return scene.predictedPosition(i, t);
    if (scene.time() != observed_scene_time) {
      observed.resize(bodies.size());
      for (std::size_t k = 0; k < bodies.size(); ++k) {
        if (bodies[k].moving) observed[k] = observedMotion(scene, k, options.history_window);
      }
      observed_scene_time = scene.time();
    }
    return observed[i].at(t);
  }

  ObstaclePose predictedPose(const DynamicScene& scene, std::size_t i, double t) {
    ObstaclePose pose;
    pose.translation = predictedCentre(scene, i, t);
    pose.rotation = scene.scene().obstacles[i].rotation;
    return pose;
  }

  void updateWorldAABB(Body& b) const {
    const Eigen::Vector3d& c = b.center;
    const Eigen::Matrix3d& R = b.rotation;
    Eigen::Vector3d ext = Eigen::Vector3d::Zero();
    switch (b.kind) {
      case ShapeKind::Circle:
        ext = Eigen::Vector3d(b.radius, b.radius, kAabbHalfHeight2D);
        break;
      case ShapeKind::Box2D: {
        const Eigen::Matrix2d A = R.topLeftCorner<2, 2>().cwiseAbs();
        ext << A * b.half.head<2>(), kAabbHalfHeight2D;
        break;
      }
      case ShapeKind::Polygon: {
        Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
        Eigen::Vector2d hi = -lo;
        for (int k = 0; k < b.edge_count; ++k) {
          const Eigen::Vector2d v = R.topLeftCorner<2, 2>() * edges[b.edge_begin + k].a;
          lo = lo.cwiseMin(v);
          hi = hi.cwiseMax(v);
        }
        b.object->setWorldAABB(Eigen::Vector3d(c.x() + lo.x(), c.y() + lo.y(), -kAabbHalfHeight2D),
                               Eigen::Vector3d(c.x() + hi.x(), c.y() + hi.y(), kAabbHalfHeight2D));
        return;
      }
      case ShapeKind::Sphere:
        ext = Eigen::Vector3d::Constant(b.radius);
        break;
      case ShapeKind::Box3D:
        ext = R.cwiseAbs() * b.half;
        break;
      case ShapeKind::Cylinder:
      case ShapeKind::Capsule: {
        const Eigen::Vector3d axis = R.col(2);
        for (int i = 0; i < 3; ++i) {
          // Extent of a disc of radius r with normal `axis` along world axis i is
          // r * sqrt(1 - axis_i^2); a capsule's end caps are balls instead.
          const double disc = b.kind == ShapeKind::Cylinder
                                  ? b.radius * std::sqrt(std::max(0.0, 1.0 - axis[i] * axis[i]))
                                  : b.radius;
          ext[i] = b.half_length * std::abs(axis[i]) + disc;
        }
        break;
      }
    }
    if (dim == 2) {
      b.object->setWorldAABB(Eigen::Vector3d(c.x() - ext.x(), c.y() - ext.y(), -ext.z()),
                             Eigen::Vector3d(c.x() + ext.x(), c.y() + ext.y(), ext.z()));
    } else {
      b.object->setWorldAABB(c - ext, c + ext);
    }
  }

  void place(Body& b, const ObstaclePose& pose) const {
    b.center = pose.translation;
    b.rotation = pose.rotation;
    if (dim == 2) b.center.z() = 0.0;
    fcl::Transform3d tf = fcl::Transform3d::Identity();
    tf.linear() = b.rotation;
    tf.translation() = b.center;
    b.object->setTransform(tf);
    updateWorldAABB(b);
  }

  // Exact signed distance from p (already projected to the plane in 2D) to body i.
  void evaluate(std::size_t i, const Eigen::Vector3d& p, ObstacleDistance& od) const {
    const Body& b = bodies[i];
    if (options.narrowphase == SceneDistanceOptions::Narrowphase::FclClosedForm &&
        b.fcl_closed_form && evaluateFcl(b, p, od)) {
      od.obstacle = i;
      return;
    }
    evaluateAt(i, p, b.center, od);
  }

  // The exact routine with body i's reference point at `center` (its rotation is fixed).
  void evaluateAt(std::size_t i, const Eigen::Vector3d& p, const Eigen::Vector3d& center,
                  ObstacleDistance& od) const {
    const Body& b = bodies[i];
    od.obstacle = i;
    const Eigen::Vector3d w = p - center;
    switch (b.kind) {
      case ShapeKind::Circle: {
        // A disc is rotation invariant: work in world axes directly.
        Eigen::Vector2d g;
        od.distance = detail::pointBall<2>(w.head<2>(), b.radius, g);
        od.gradient << g, 0.0;
        return;
      }
      case ShapeKind::Box2D:
      case ShapeKind::Polygon: {
        const Eigen::Matrix2d R = b.rotation.topLeftCorner<2, 2>();
        const Eigen::Vector2d q = R.transpose() * w.head<2>();
        Eigen::Vector2d g;
        od.distance = b.kind == ShapeKind::Box2D
                          ? detail::pointBox<2>(q, b.half.head<2>(), g)
                          : detail::pointPolygon(q, edges.data() + b.edge_begin, b.edge_count, g);
        od.gradient << R * g, 0.0;
        return;
      }
      case ShapeKind::Sphere:
        od.distance = detail::pointBall<3>(w, b.radius, od.gradient);
        return;
      case ShapeKind::Box3D:
      case ShapeKind::Cylinder:
      case ShapeKind::Capsule: {
        const Eigen::Vector3d q = b.rotation.transpose() * w;
        Eigen::Vector3d g;
        if (b.kind == ShapeKind::Box3D) {
          od.distance = detail::pointBox<3>(q, b.half, g);
        } else if (b.kind == ShapeKind::Cylinder) {
          od.distance = detail::pointCylinder(q, b.radius, b.half_length, g);
        } else {
          od.distance = detail::pointCapsule(q, b.radius, b.half_length, g);
        }
        od.gradient = b.rotation * g;
        return;
      }
    }
  }

  // True if body i certainly has d(p) >= cutoff: outside its bounding ball by at least the
  // cut-off (d >= |p - c| - bound), or a cut-off below -bound (no point is that deep). Exact, so
  // it cannot change a result; it only skips work (brute force, AABB false positives).
  bool beyond(std::size_t i, const Eigen::Vector3d& p, double cutoff) const {
    if (bodies[i].absent) return true;
    return beyondAt(i, p, cutoff, bodies[i].center);
  }
  // The same for body i's reference point at `center` (its presence is the caller's business).
  bool beyondAt(std::size_t i, const Eigen::Vector3d& p, double cutoff,
                const Eigen::Vector3d& center) const {
    const double reach = cutoff + bodies[i].bound;
    if (!(reach > 0.0)) return true;
    return (p - center).squaredNorm() >= reach * reach;
  }

  // ---- prepared times ----

  static std::uint64_t timeKey(double t) {
    std::uint64_t k = 0;
    std::memcpy(&k, &t, sizeof k);
    return k;
  }
  std::size_t slotOf(std::uint64_t key) const {
    return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ULL) >> frames.shift);
  }

  // Index of prepared time t, or -1 (not prepared, or predicted frames of another scene time).
  int findFrame(const DynamicScene& scene, double t) const {
    if (!frames.active) return -1;
    if (options.poses == SceneDistanceOptions::Poses::Predicted &&
        scene.time() != frames.scene_time) {
      return -1;
    }
    const std::uint64_t key = timeKey(t);
    const std::size_t mask = frames.slot_time.size() - 1;
    for (std::size_t h = slotOf(key);; h = (h + 1) & mask) {
      const int f = frames.slot_time[h];
      if (f < 0) return -1;
      if (frames.slot_key[h] == key) return f;
    }
  }

  // (Re)builds the grid of group g for cut-offs up to `cutoff`: the union, per included body, of
  // its inflated bounding ball at every time of the group (an axis-aligned box).
  void buildGroupGrid(int g, double cutoff) {
    const std::size_t m = frames.included.size();
    const double c = std::max(cutoff, 0.0) + kQueryMargin;
    frames.lo.resize(m);
    frames.hi.resize(m);
    const Eigen::Vector3d inf = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    for (std::size_t k = 0; k < m; ++k) {
      frames.lo[k] = inf;
      frames.hi[k] = -inf;
    }
    for (std::size_t f = 0; f < frames.times.size(); ++f) {
      if (frames.group[f] != g) continue;
      const Eigen::Vector3d* centers = frames.centers.data() + f * m;
      for (std::size_t k = 0; k < m; ++k) {
        frames.lo[k] = frames.lo[k].cwiseMin(centers[k]);
        frames.hi[k] = frames.hi[k].cwiseMax(centers[k]);
      }
    }
    for (std::size_t k = 0; k < m; ++k) {
      const Eigen::Vector3d r = Eigen::Vector3d::Constant(bodies[frames.included[k]].bound + c);
      frames.lo[k] -= r;
      frames.hi[k] += r;
      if (dim == 2) frames.lo[k].z() = frames.hi[k].z() = 0.0;
    }
    // Cells hold indices into `included`.
    frames.grids[static_cast<std::size_t>(g)].build(dim, frames.lo.data(), frames.hi.data(), m, c);
  }

  // ---- where the obstacles can be (the reach index) ----

  // Fills reach: the box of every reference point body i's true motion can take (exact bounds
  // of DynamicScene's motions, inflated by reachMargin against rounding), and the cell grid
  // over the static bodies' bounding balls.
  void buildReach(const Scene& s) {
    const std::size_t n = bodies.size();
    reach.lo.resize(n);
    reach.hi.resize(n);
    std::vector<Eigen::Vector3d> ball_lo, ball_hi;
    for (std::size_t i = 0; i < n; ++i) {
      const Obstacle& o = s.obstacles[i];
      const MotionSpec& mo = o.motion;
      Eigen::Vector3d lo = bodies[i].center, hi = bodies[i].center;  // the pose at t = 0
      const auto hull = [&](const Vec3& p) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      };
      switch (mo.kind) {
        case MotionKind::Static:
          break;
        case MotionKind::Bounce:  // each moving axis folds into [lower, upper] (or starts out)
          for (int d = 0; d < dim; ++d) {
            if (mo.velocity[d] == 0.0) continue;
            lo[d] = std::min({lo[d], mo.lower[d], mo.upper[d]});
            hi[d] = std::max({hi[d], mo.lower[d], mo.upper[d]});
          }
          break;
        case MotionKind::Waypoints:  // along the legs of the closed loop
          for (const Vec3& p : mo.points) hull(p);
          break;
        case MotionKind::Track:  // linear between samples, held outside them
          lo = hi = mo.points.empty() ? Eigen::Vector3d::Zero() : Eigen::Vector3d(mo.points[0]);
          for (const Vec3& p : mo.points) hull(p);
          break;
        case MotionKind::RandomAcceleration:  // reflected off the workspace bounds
          for (int d = 0; d < dim; ++d) {
            lo[d] = std::min({lo[d], s.workspace.lower[d], s.workspace.upper[d]});
            hi[d] = std::max({hi[d], s.workspace.lower[d], s.workspace.upper[d]});
          }
          break;
      }
      if (dim == 2) lo.z() = hi.z() = 0.0;
      reach.lo[i] = lo.array() - reachMargin(lo);
      reach.hi[i] = hi.array() + reachMargin(hi);
      const bool bounded = reach.lo[i].allFinite() && reach.hi[i].allFinite();
      if (bodies[i].moving || !bounded) {
        reach.moving_ids.push_back(i);  // tested one by one (an unbounded static body too)
      } else {
        const Eigen::Vector3d r = Eigen::Vector3d::Constant(bodies[i].bound);
        reach.static_ids.push_back(i);
        ball_lo.push_back(reach.lo[i] - r);
        ball_hi.push_back(reach.hi[i] + r);
      }
    }
    reach.statics_valid =
        reach.statics.build(dim, ball_lo.data(), ball_hi.data(), ball_lo.size(), kReachCell);
    reach.stamp.assign(n, 0);
    reach.moving_seq.resize(reach.moving_ids.size());
    for (std::size_t k = 0; k < reach.moving_seq.size(); ++k) reach.moving_seq[k] = k;
  }

  // Room added to a reach box around its corner x against rounding in the motions [m]: far
  // above the few ulps their expressions can be off.
  static Eigen::Array3d reachMargin(const Eigen::Vector3d& x) {
    return 1e-6 + 1e-9 * x.array().abs();
  }

  // Every body whose reference point may lie, at some time in [t0, t1] (poses true or predicted),
  // within `pad` of the box [lo, hi], plus its bound when `with_bound`; ascending and distinct,
  // into `out`. A superset: the callers test the centres themselves. Static bodies come from
  // the cell grid (cost: what is near the box), moving ones are tested one by one: true poses
  // by their reach box, predicted ones by the box of their predictions at t0 and t1 (each
  // component of a constant-velocity prediction is monotone in t, in floating point too).
  void nearBodies(const DynamicScene& scene, bool predicted, double t0, double t1,
                  const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double pad, bool with_bound,
                  std::vector<std::size_t>& out) {
    out.clear();
    const auto overlaps = [&](std::size_t i, const Eigen::Vector3d& blo,
                              const Eigen::Vector3d& bhi) {
      const double r = pad + (with_bound ? bodies[i].bound : 0.0);
      for (int a = 0; a < dim; ++a) {
        if (!(blo[a] <= hi[a] + r) || !(bhi[a] >= lo[a] - r)) return false;
      }
      return true;
    };
    if (reach.statics_valid) {
      if (++reach.epoch == 0) {  // wrapped: forget every stamp
        std::fill(reach.stamp.begin(), reach.stamp.end(), 0u);
        reach.epoch = 1;
      }
      const Eigen::Vector3d r = Eigen::Vector3d::Constant(pad);
      reach.statics.forEachInBox(lo - r, hi + r, [&](std::size_t k) {
        const std::size_t i = reach.static_ids[k];
        if (reach.stamp[i] == reach.epoch) return;
        reach.stamp[i] = reach.epoch;
        if (overlaps(i, reach.lo[i], reach.hi[i])) out.push_back(i);
      });
    } else {
      for (const std::size_t i : reach.static_ids) {
        if (overlaps(i, reach.lo[i], reach.hi[i])) out.push_back(i);
      }
    }
    const Scene& s = scene.scene();
    for (const std::size_t i : reach.moving_ids) {
      const MotionSpec& mo = s.obstacles[i].motion;
      if (!bodies[i].moving) {  // a static body without a finite box
        out.push_back(i);
        continue;
      }
      if (predicted) {
        if (!scene.predictedPresent(i, t0)) continue;  // absent at every time
        Eigen::Vector3d a = predictedCentre(scene, i, t0), b = predictedCentre(scene, i, t1);
        if (dim == 2) a.z() = b.z() = 0.0;
        const Eigen::Vector3d blo = a.cwiseMin(b), bhi = a.cwiseMax(b);
        const Eigen::Vector3d plo = blo.array() - reachMargin(blo);
        const Eigen::Vector3d phi = bhi.array() + reachMargin(bhi);
        // Non-finite predictions fail every comparison: keep the body then.
        if (!(plo.allFinite() && phi.allFinite()) || overlaps(i, plo, phi)) out.push_back(i);
      } else {
        if (!(mo.present_from <= t1 && mo.present_until >= t0)) continue;  // absent throughout
        if (overlaps(i, reach.lo[i], reach.hi[i])) out.push_back(i);
      }
    }
    std::sort(out.begin(), out.end());
  }

  // Body i's reference point at time t as ensurePoses() would place it (true or predicted), and
  // whether it is there then.
  bool centreAt(const DynamicScene& scene, std::size_t i, double t, Eigen::Vector3d& c) {
    const Body& b = bodies[i];
    if (!b.moving) {
      c = b.center;
      return !b.absent;
    }
    const bool predicted = options.poses == SceneDistanceOptions::Poses::Predicted;
    c = predicted ? predictedCentre(scene, i, t) : Eigen::Vector3d(scene.position(i, t));
    if (dim == 2) c.z() = 0.0;
    return predicted ? scene.predictedPresent(i, t) : scene.present(i, t);
  }

  // minDistance() with the exact narrowphase: every body in index order (ties go to the lowest
  // index, strict < against the best so far, as in the cached-pose scan), a moving body's centre
  // made only when its reach box (true poses) can hold one below the best, and no obstacle
  // placed: no FCL transform, no cache invalidated, so its cost follows the moving obstacles
  // near the query instead of all of them.
  void nearestScan(const DynamicScene& scene, const Eigen::Vector3d& q, double t,
                   ObstacleDistance& best) {
    const bool predicted = options.poses == SceneDistanceOptions::Poses::Predicted;
    ObstacleDistance od;
    Eigen::Vector3d c;
    for (std::size_t i = 0; i < bodies.size(); ++i) {
      if (bodies[i].moving && !predicted) {
        const double r = best.distance + bodies[i].bound;
        if (!(r > 0.0)) continue;  // nothing is that deep
        double gap2 = 0.0;         // squared distance from q to the reach box
        for (int a = 0; a < dim; ++a) {
          const double g = std::max({reach.lo[i][a] - q[a], q[a] - reach.hi[i][a], 0.0});
          gap2 += g * g;
        }
        if (gap2 >= r * r) continue;  // every centre it can have is beyond the best
      }
      if (!centreAt(scene, i, t, c) || beyondAt(i, q, best.distance, c)) continue;
      evaluateAt(i, q, c, od);
      if (od.distance < best.distance) best = od;
    }
  }

  void prepare(const DynamicScene& scene, const std::vector<double>& times, double cutoff,
               const Eigen::Vector3d* region_lo = nullptr,
               const Eigen::Vector3d* region_hi = nullptr) {
    const bool predicted = options.poses == SceneDistanceOptions::Poses::Predicted;
    // FCL's narrowphase reads the objects' transforms: it keeps the single-time cache.
    if (options.narrowphase != SceneDistanceOptions::Narrowphase::Exact || moving_objects.empty()) {
      frames.active = false;
      return;
    }
    frames.request.assign(times.begin(), times.end());
    std::sort(frames.request.begin(), frames.request.end());
    frames.request.erase(std::unique(frames.request.begin(), frames.request.end()),
                         frames.request.end());
    for (const double t : frames.request) {
      if (!std::isfinite(t) || t < 0.0) {
        throw std::invalid_argument("SceneDistance::prepareTimes: times must be finite and >= 0");
      }
    }
    const double scene_time = predicted ? scene.time() : 0.0;
    const bool same_poses = frames.active && frames.request == frames.times &&
                            (!predicted || scene_time == frames.scene_time);
    const bool region = region_lo != nullptr && region_hi != nullptr;
    const bool same_region =
        region == frames.region &&
        (!region || (frames.region_lo == *region_lo && frames.region_hi == *region_hi));
    if (same_poses && same_region && !(cutoff > frames.include_cutoff)) return;
    frames.region = region;
    if (region) {
      frames.region_lo = *region_lo;
      frames.region_hi = *region_hi;
    }
    const std::size_t count = frames.request.size();
    if (!same_poses) {
      frames.times.swap(frames.request);
      frames.scene_time = scene_time;
      // Groups of consecutive times within frame_group_span of the group's first.
      frames.group.resize(count);
      frames.groups = 0;
      double first = 0.0;
      for (std::size_t f = 0; f < count; ++f) {
        if (f == 0 || !(frames.times[f] - first < options.frame_group_span)) {
          first = frames.times[f];
          ++frames.groups;
        }
        frames.group[f] = frames.groups - 1;
      }
      if (frames.grids.size() < static_cast<std::size_t>(frames.groups)) {
        frames.grids.resize(static_cast<std::size_t>(frames.groups));
      }
      // Hash table at most half full.
      std::size_t slots = 4;
      int bits = 2;
      while (slots < 2 * count) {
        slots *= 2;
        ++bits;
      }
      frames.shift = 64 - bits;
      frames.slot_key.assign(slots, 0);
      frames.slot_time.assign(slots, -1);
      for (std::size_t f = 0; f < count; ++f) {
        const std::uint64_t key = timeKey(frames.times[f]);
        std::size_t h = slotOf(key);
        while (frames.slot_time[h] >= 0) h = (h + 1) & (slots - 1);
        frames.slot_key[h] = key;
        frames.slot_time[h] = static_cast<int>(f);
      }
    }
    poseIncluded(scene, cutoff);
    frames.cutoff = -1.0;  // no grids (few obstacles, or no finite cut-off to build them for)
    if (grid.enabled && cutoff <= kGridMaxCutoff) {
      frames.cutoff = std::max(cutoff, 0.0);
      for (int g = 0; g < frames.groups; ++g) buildGroupGrid(g, frames.cutoff);
    }
    frames.active = true;
  }

  // Chooses the included bodies and makes their centres at every prepared time. Without a
  // region: every body. With one: the bodies that come within the cut-off of the region at one
  // of the times, found through the reach index, so that only those (not the scene's) are posed.
  void poseIncluded(const DynamicScene& scene, double cutoff) {
    const bool predicted = options.poses == SceneDistanceOptions::Poses::Predicted;
    const std::size_t count = frames.times.size();
    frames.include_cutoff = std::max(cutoff, 0.0);
    std::vector<std::size_t>& posed = frames.posed;
    if (frames.region && count > 0) {
      const double pad = frames.include_cutoff + kQueryMargin;
      nearBodies(scene, predicted, frames.times.front(), frames.times.back(), frames.region_lo,
                 frames.region_hi, pad, true, posed);
    } else {
      posed.resize(bodies.size());
      for (std::size_t i = 0; i < posed.size(); ++i) posed[i] = i;
    }
    const std::size_t p = posed.size();
    // Constant velocity: the same expression as DynamicScene::predictedPosition, from the
    // kinematics at the scene time read once per obstacle instead of once per time.
    if (predicted) {
      frames.now_p.resize(p);
      frames.now_v.resize(p);
      frames.linear.resize(p);
      for (std::size_t k = 0; k < p; ++k) {
        const std::size_t i = posed[k];
        frames.linear[k] = scene.scene().obstacles[i].motion.kind != MotionKind::Track;
        if (!bodies[i].moving || !frames.linear[k]) continue;
        frames.now_p[k] = scene.position(i, scene.time());
        frames.now_v[k] = scene.velocity(i, scene.time());
      }
    }
    frames.pose_scratch.resize(count * p);
    frames.absent_scratch.assign(count * p, 0);
    for (std::size_t f = 0; f < count; ++f) {
      const double t = frames.times[f];
      Eigen::Vector3d* centers = frames.pose_scratch.data() + f * p;
      char* absent = frames.absent_scratch.data() + f * p;
      for (std::size_t k = 0; k < p; ++k) {
        const std::size_t i = posed[k];
        if (!bodies[i].moving) {
          centers[k] = bodies[i].center;  // placed once, never moved
          absent[k] = bodies[i].absent ? 1 : 0;
          continue;
        }
        absent[k] = (predicted ? scene.predictedPresent(i, t) : scene.present(i, t)) ? 0 : 1;
        Eigen::Vector3d c;
        if (predicted && (!frames.linear[k] || fitted())) {
          // A recorded track predicts from its samples, a fitted motion from its history.
          c = predictedCentre(scene, i, t);
        } else {
          c = predicted ? Eigen::Vector3d(frames.now_p[k] + frames.now_v[k] * (t - scene.time()))
                        : Eigen::Vector3d(scene.position(i, t));
        }
        if (dim == 2) c.z() = 0.0;
        centers[k] = c;
      }
    }
    // The exact rule: a body is included when its centre lies within its bound plus the
    // cut-off of the region at one of the times it is present (every posed body without a
    // region). Queries outside the region or with a larger cut-off take the unprepared path.
    frames.keep.clear();
    for (std::size_t k = 0; k < p; ++k) {
      const std::size_t i = posed[k];
      bool near = !frames.region;
      const double reach_i = bodies[i].bound + frames.include_cutoff + kQueryMargin;
      const Eigen::Vector3d lo = frames.region_lo.array() - reach_i;
      const Eigen::Vector3d hi = frames.region_hi.array() + reach_i;
      for (std::size_t f = 0; !near && f < count; ++f) {
        if (frames.absent_scratch[f * p + k]) continue;
        const Eigen::Vector3d& c = frames.pose_scratch[f * p + k];
        near = (c.head(dim).array() >= lo.head(dim).array()).all() &&
               (c.head(dim).array() <= hi.head(dim).array()).all();
      }
      if (near) frames.keep.push_back(k);
    }
    const std::size_t m = frames.keep.size();
    frames.included.resize(m);
    for (std::size_t j = 0; j < m; ++j) frames.included[j] = posed[frames.keep[j]];
    frames.centers.resize(count * m);
    frames.absent.resize(count * m);
    for (std::size_t f = 0; f < count; ++f) {
      for (std::size_t j = 0; j < m; ++j) {
        frames.centers[f * m + j] = frames.pose_scratch[f * p + frames.keep[j]];
        frames.absent[f * m + j] = frames.absent_scratch[f * p + frames.keep[j]];
      }
    }
  }

  // distances() at prepared time f; false (nothing added) for a query the preparation does not
  // cover: outside the promised region, or with a larger cut-off than its bodies were chosen for.
  bool framedDistances(int f, const Eigen::Vector3d& q, double cutoff,
                       std::vector<ObstacleDistance>& out) {
    if (frames.region && (cutoff > frames.include_cutoff ||
                          (q.head(dim).array() < frames.region_lo.head(dim).array()).any() ||
                          (q.head(dim).array() > frames.region_hi.head(dim).array()).any())) {
      return false;
    }
    const std::size_t m = frames.included.size();
    const Eigen::Vector3d* centers = frames.centers.data() + static_cast<std::size_t>(f) * m;
    const char* absent = frames.absent.data() + static_cast<std::size_t>(f) * m;
    ObstacleDistance od;
    if (grid.enabled && cutoff <= kGridMaxCutoff) {
      if (cutoff > frames.cutoff) {  // a larger cut-off than prepared for: rebuild (rare)
        frames.cutoff = cutoff;
        for (int g = 0; g < frames.groups; ++g) buildGroupGrid(g, frames.cutoff);
      }
      const detail::CellGrid& cells = frames.grids[static_cast<std::size_t>(frames.group[f])];
      if (cells.valid()) {  // else no grid at this extent: scan
        const auto [first, last] = cells.cell(q);
        for (const std::size_t* it = first; it != last; ++it) {
          const std::size_t k = *it;
          const std::size_t i = frames.included[k];
          if (absent[k] || beyondAt(i, q, cutoff, centers[k])) continue;
          evaluateAt(i, q, centers[k], od);
          if (od.distance < cutoff) out.push_back(od);
        }
        return true;
      }
    }
    for (std::size_t k = 0; k < m; ++k) {
      const std::size_t i = frames.included[k];
      if (absent[k] || beyondAt(i, q, cutoff, centers[k])) continue;
      evaluateAt(i, q, centers[k], od);
      if (od.distance < cutoff) out.push_back(od);
    }
    return true;
  }

  // FCL's closed form for a separated probe sphere; false when FCL reports contact (then the
  // exact routine answers). FCL 0.7 returns the nearest points in the world frame for these
  // shape pairs (verified against the analytic values in tests/distance).
  bool evaluateFcl(const Body& b, const Eigen::Vector3d& p, ObstacleDistance& od) const {
    fcl::Transform3d probe_tf = fcl::Transform3d::Identity();
    probe_tf.translation() = p;
    const fcl::DistanceRequestd request(true /*nearest points*/, false /*unsigned*/);
    fcl::DistanceResultd result;
    fcl::distance(b.geometry.get(), b.object->getTransform(), probe.get(), probe_tf, request,
                  result);
    if (!(result.min_distance > 0.0)) return false;
    Eigen::Vector3d diff = p - result.nearest_points[0];
    if (dim == 2) diff.z() = 0.0;
    const double n = diff.norm();
    if (!(n > 0.0)) return false;
    od.distance = result.min_distance + kProbeRadius;
    od.gradient = diff / n;
    return true;
  }

  void ensurePoses(const DynamicScene& scene, double t) {
    const bool predicted = options.poses == SceneDistanceOptions::Poses::Predicted;
    const double scene_time = predicted ? scene.time() : 0.0;
    if (t == cached_t && scene_time == cached_scene_time) return;
    cached_t = t;
    cached_scene_time = scene_time;
    if (moving_objects.empty()) return;
    for (std::size_t i = 0; i < bodies.size(); ++i) {
      if (!bodies[i].moving) continue;
      place(bodies[i], predicted ? predictedPose(scene, i, t) : scene.pose(i, t));
      bodies[i].absent = !(predicted ? scene.predictedPresent(i, t) : scene.present(i, t));
    }
    // The objects' AABBs are current; the tree is refitted lazily (useTree()), the grid rebuilt
    // lazily (useGrid()).
    tree_stale = true;
    queries_since_move = 0;
    grid.valid = false;
    grid.queries_since_move = 0;
  }

  // Builds `cells` over the bodies `ids` (at their cached poses) for queries up to `cutoff`,
  // with at most max_cells cells; false when their extent is not finite in double precision
  // (CellGrid::build).
  bool buildCells(detail::CellGrid& cells, const std::vector<std::size_t>& ids, double cutoff,
                  std::size_t max_cells) {
    const double c = std::max(cutoff, 0.0) + kQueryMargin;
    const std::size_t n = ids.size();
    grid.lo.resize(n);
    grid.hi.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      const Body& b = bodies[ids[k]];
      const Eigen::Vector3d r = Eigen::Vector3d::Constant(b.bound + c);
      grid.lo[k] = b.center - r;
      grid.hi[k] = b.center + r;
    }
    return cells.build(dim, grid.lo.data(), grid.hi.data(), n, c, max_cells);
  }

  // The static obstacles' grid for queries with this cut-off (built here once per cut-off
  // class); null when the grids are off or cannot be built (then the tree or the scan answers
  // every query).
  const detail::CellGrid* staticGrid(double cutoff) {
    if (!grid.enabled || !(cutoff <= kGridMaxCutoff)) return nullptr;
    int level = 0;
    double c = kStaticGridFirstCutoff;
    while (c < cutoff && level + 1 < kStaticGridLevels) {
      c *= 2.0;
      ++level;
    }
    c = std::min(std::max(c, cutoff), kGridMaxCutoff);
    StaticGrid& g = static_grids[static_cast<std::size_t>(level)];
    if (g.valid) return &g.cells;
    if (!buildCells(g.cells, reach.static_ids, c, detail::CellGrid::kMaxCells)) {
      grid.enabled = false;
      return nullptr;
    }
    g.valid = true;
    return &g.cells;
  }

  // Whether the moving obstacles' grid answers this query (else they are scanned); (re)builds
  // it once enough queries were made at the current poses, or when the cut-off grew.
  bool useMovingGrid(double cutoff) {
    if (grid.broken) return false;
    if (grid.valid && cutoff <= grid.cutoff) return true;
    if (!grid.valid && grid.queries_since_move++ < options.broadphase_refresh_after) return false;
    const double c = grid.valid ? std::max(cutoff, grid.cutoff) : cutoff;
    const std::size_t budget = std::max<std::size_t>(64, 16 * reach.moving_ids.size());
    if (!buildCells(grid.cells, reach.moving_ids, c,
                    std::min(budget, detail::CellGrid::kMaxCells))) {
      grid.broken = true;
      grid.valid = false;
      return false;
    }
    grid.cutoff = c;
    grid.valid = true;
    return true;
  }

  // Whether this query may use the tree; refits it once enough queries were made at this time.
  bool useTree() {
    if (!manager) return false;
    if (!tree_stale) return true;
    if (queries_since_move++ < options.broadphase_refresh_after) return false;
    manager->update(moving_objects);  // re-inserts the moved leaves, then rebalances a little
    tree_stale = false;
    return true;
  }

  // Indices (sorted) of the obstacles whose AABB overlaps the cube of half width `radius`
  // (+ margin) around p.
  void gather(const Eigen::Vector3d& p, double radius) {
    candidates.clear();
    const Eigen::Vector3d half = Eigen::Vector3d::Constant(radius + kQueryMargin);
    query->setWorldAABB(p - half, p + half);
    manager->collide(query.get(), &candidates, &gatherCandidate);
    std::sort(candidates.begin(), candidates.end());
  }
};

SceneDistance::SceneDistance(const DynamicScene& scene, SceneDistanceOptions options)
    : scene_(scene), impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  const Scene& s = scene.scene();
  m.dim = s.dimension();
  if (m.dim != 2 && m.dim != 3)
    throw std::invalid_argument("SceneDistance: dimension must be 2 or 3");
  if (!(options.history_window >= 0.0) || !std::isfinite(options.history_window)) {
    throw std::invalid_argument("SceneDistance: history_window must be finite and >= 0");
  }
  m.options = options;
  const std::size_t n = s.obstacles.size();
  m.bodies.resize(n);
  std::vector<fcl::CollisionObjectd*> all_objects;
  all_objects.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Obstacle& o = s.obstacles[i];
    const Shape& shape = o.shape;
    Impl::Body& b = m.bodies[i];
    b.kind = shape.kind;
    b.moving = o.isMoving();
    const bool shape_is_2d = shape.kind == ShapeKind::Circle || shape.kind == ShapeKind::Box2D ||
                             shape.kind == ShapeKind::Polygon;
    if (shape_is_2d != (m.dim == 2)) {
      throw std::invalid_argument("SceneDistance: obstacle '" + o.name + "' has shape " +
                                  toString(shape.kind) + " in a " + std::to_string(m.dim) +
                                  "D scene");
    }
    switch (shape.kind) {
      case ShapeKind::Circle:
        b.radius = shape.radius;
        b.bound = shape.radius;
        b.geometry = std::make_shared<fcl::Cylinderd>(shape.radius, 2.0 * kExtrusionHalfHeight);
        b.fcl_closed_form = true;
        break;
      case ShapeKind::Box2D:
        b.half = Eigen::Vector3d(0.5 * shape.size.x(), 0.5 * shape.size.y(), kExtrusionHalfHeight);
        b.bound = b.half.head<2>().norm();
        b.geometry =
            std::make_shared<fcl::Boxd>(shape.size.x(), shape.size.y(), 2.0 * kExtrusionHalfHeight);
        b.fcl_closed_form = true;
        break;
      case ShapeKind::Polygon: {
        const auto& v = shape.vertices;
        const int count = static_cast<int>(v.size());
        if (count < 3) {
          throw std::invalid_argument("SceneDistance: polygon '" + o.name +
                                      "' has fewer than 3 vertices");
        }
        // The contract says CCW; accept CW too (reverse), as a scene built in code may slip.
        double area2 = 0.0;
        for (int k = 0; k < count; ++k) {
          const Eigen::Vector2d& a = v[k];
          const Eigen::Vector2d& c = v[(k + 1) % count];
          area2 += a.x() * c.y() - a.y() * c.x();
        }
        std::vector<Eigen::Vector2d> ccw(v.begin(), v.end());
        if (area2 < 0.0) std::reverse(ccw.begin(), ccw.end());
        b.edge_begin = static_cast<int>(m.edges.size());
        b.edge_count = count;
        for (int k = 0; k < count; ++k) {
          detail::PolygonEdge edge;
          edge.a = ccw[k];
          b.bound = std::max(b.bound, ccw[k].norm());
          edge.e = ccw[(k + 1) % count] - ccw[k];
          const double len = edge.e.norm();
          if (!(len > 0.0)) {
            throw std::invalid_argument("SceneDistance: polygon '" + o.name +
                                        "' has a zero-length edge");
          }
          edge.n = Eigen::Vector2d(edge.e.y(), -edge.e.x()) / len;
          edge.inv_len2 = 1.0 / (len * len);
          m.edges.push_back(edge);
        }
        // FCL prism: bottom ring 0..n-1 at -H, top ring n..2n-1 at +H; faces outward.
        auto verts = std::make_shared<std::vector<Eigen::Vector3d>>();
        for (int k = 0; k < count; ++k)
          verts->emplace_back(ccw[k].x(), ccw[k].y(), -kExtrusionHalfHeight);
        for (int k = 0; k < count; ++k)
          verts->emplace_back(ccw[k].x(), ccw[k].y(), kExtrusionHalfHeight);
        auto faces = std::make_shared<std::vector<int>>();
        faces->push_back(count);
        for (int k = count - 1; k >= 0; --k) faces->push_back(k);
        faces->push_back(count);
        for (int k = 0; k < count; ++k) faces->push_back(count + k);
        for (int k = 0; k < count; ++k) {
          const int k1 = (k + 1) % count;
          faces->insert(faces->end(), {4, k, k1, count + k1, count + k});
        }
        b.geometry = std::make_shared<fcl::Convexd>(verts, count + 2, faces);
        break;
      }
      case ShapeKind::Sphere:
        b.radius = shape.radius;
        b.bound = shape.radius;
        b.geometry = std::make_shared<fcl::Sphered>(shape.radius);
        b.fcl_closed_form = true;
        break;
      case ShapeKind::Box3D:
        b.half = 0.5 * shape.size;
        b.bound = b.half.norm();
        b.geometry = std::make_shared<fcl::Boxd>(shape.size.x(), shape.size.y(), shape.size.z());
        b.fcl_closed_form = true;
        break;
      case ShapeKind::Cylinder:
      case ShapeKind::Capsule:
        b.radius = shape.radius;
        b.half_length = 0.5 * shape.length;
        b.bound = shape.kind == ShapeKind::Cylinder ? std::hypot(b.radius, b.half_length)
                                                    : b.radius + b.half_length;
        if (shape.kind == ShapeKind::Cylinder) {
          b.geometry = std::make_shared<fcl::Cylinderd>(shape.radius, shape.length);
        } else {
          b.geometry = std::make_shared<fcl::Capsuled>(shape.radius, shape.length);
        }
        b.fcl_closed_form = true;
        break;
    }
    // Inflate the bounding radius a little so that rounding can never make beyond() reject an
    // obstacle whose exact distance is just under the cut-off.
    b.bound = b.bound * (1.0 + 1e-9) + 1e-9;
    b.object = std::make_unique<BroadphaseObject>(b.geometry);
    b.object->setUserData(reinterpret_cast<void*>(static_cast<std::uintptr_t>(i)));
    // Static obstacles are placed once; moving ones at every new query time.
    m.place(b, scene.pose(i, 0.0));
    b.absent = !scene.present(i, 0.0);
    all_objects.push_back(b.object.get());
    if (b.moving) m.moving_objects.push_back(b.object.get());
  }
  m.candidates.reserve(n);
  m.buildReach(s);
  m.map = s.map;
  if (m.map && m.dim != 2) throw std::invalid_argument("SceneDistance: a map needs a 2D scene");
  m.grid.enabled = m.options.use_grid &&
                   n >= static_cast<std::size_t>(std::max(0, m.options.grid_min_obstacles));
  if (m.grid.enabled) {  // buildCells' scratch, so that a query never allocates it
    m.grid.lo.resize(n);
    m.grid.hi.resize(n);
  }
  m.query = std::make_unique<BroadphaseObject>(std::make_shared<fcl::Sphered>(1.0));
  m.probe = std::make_shared<fcl::Sphered>(kProbeRadius);
  // Below broadphase_min_obstacles the tree is never built: useTree() then always scans.
  if (m.options.use_broadphase &&
      n >= static_cast<std::size_t>(std::max(0, m.options.broadphase_min_obstacles))) {
    m.manager = std::make_unique<fcl::DynamicAABBTreeCollisionManagerd>();
    m.manager->registerObjects(all_objects);
    m.manager->setup();
  }
  // Everything was placed at its true t = 0 pose above; predicted poses wait for the first query.
  m.cached_t = m.options.poses == SceneDistanceOptions::Poses::Predicted
                   ? std::numeric_limits<double>::quiet_NaN()
                   : 0.0;
  m.cached_scene_time = 0.0;
}

SceneDistance::~SceneDistance() = default;

void SceneDistance::prepareTimes(const std::vector<double>& times, double cutoff) const {
  impl_->prepare(scene_, times, cutoff);
}

void SceneDistance::prepareTimesNear(const std::vector<double>& times, double cutoff,
                                     const Eigen::Vector3d& lower,
                                     const Eigen::Vector3d& upper) const {
  impl_->prepare(scene_, times, cutoff, &lower, &upper);
}

bool SceneDistance::obstacleDiscs(double t, std::vector<distance::ObstacleDisc>& out) const {
  out.clear();
  const Scene& sc = scene_.scene();
  if (sc.map) return false;
  for (std::size_t i = 0; i < sc.obstacles.size(); ++i) {
    if (!scene_.present(i, t)) continue;
    out.push_back({scene_.position(i, t), sc.obstacles[i].shape.boundingRadius()});
  }
  return true;
}

bool SceneDistance::obstacleDiscsNear(double t, const Eigen::Vector3d& lower,
                                      const Eigen::Vector3d& upper,
                                      std::vector<distance::ObstacleDisc>& out) const {
  out.clear();
  const Scene& sc = scene_.scene();
  if (sc.map) return false;
  Impl& m = *impl_;
  // True positions, as obstacleDiscs() gives them; only the bodies whose reach box meets the box.
  m.nearBodies(scene_, false, t, t, lower, upper, 0.0, false, m.reach.scratch);
  for (const std::size_t i : m.reach.scratch) {
    if (!scene_.present(i, t)) continue;
    const Vec3 c = scene_.position(i, t);
    if ((c.head(m.dim).array() < lower.head(m.dim).array()).any() ||
        (c.head(m.dim).array() > upper.head(m.dim).array()).any()) {
      continue;
    }
    out.push_back({c, sc.obstacles[i].shape.boundingRadius()});
  }
  return true;
}

int SceneDistance::dimension() const {
  return impl_->dim;
}

bool SceneDistance::isStatic(std::size_t obstacle) const {
  if (obstacle == impl_->bodies.size()) return impl_->map != nullptr;
  return obstacle < impl_->bodies.size() && !impl_->bodies[obstacle].moving;
}

bool SceneDistance::hasStaticObstacles() const {
  return impl_->map != nullptr || std::any_of(impl_->bodies.begin(), impl_->bodies.end(),
                                              [](const Impl::Body& b) { return !b.moving; });
}

void SceneDistance::distances(const Eigen::Vector3d& p, double cutoff, double t,
                              std::vector<ObstacleDistance>& out) const {
  out.clear();
  Impl& m = *impl_;
  const Eigen::Vector3d q(p.x(), p.y(), m.dim == 2 ? 0.0 : p.z());
  ObstacleDistance od;
  // The map has the highest index, so it goes last to keep `out` ordered by index.
  const auto add_map = [&]() {
    if (!m.map) return;
    Eigen::Vector2d g;
    od.obstacle = m.bodies.size();
    od.distance = m.map->signedDistance(q.head<2>(), &g);
    od.gradient << g, 0.0;
    if (od.distance < cutoff) out.push_back(od);
  };
  if (m.bodies.empty()) return add_map();
  if (const int f = m.findFrame(scene_, t); f >= 0 && m.framedDistances(f, q, cutoff, out)) {
    return add_map();
  }
  m.ensurePoses(scene_, t);
  if (const detail::CellGrid* statics = m.staticGrid(cutoff)) {
    // The static obstacles' cell and the moving ones' (their cell, or all of them), merged in
    // index order.
    auto [s, s_end] = statics->cell(q);
    const std::size_t* v = m.reach.moving_seq.data();
    const std::size_t* v_end = v + m.reach.moving_seq.size();
    if (m.useMovingGrid(cutoff)) std::tie(v, v_end) = m.grid.cells.cell(q);
    constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
    while (s != s_end || v != v_end) {
      const std::size_t a = s != s_end ? m.reach.static_ids[*s] : kNone;
      const std::size_t b = v != v_end ? m.reach.moving_ids[*v] : kNone;
      const std::size_t i = a < b ? a : b;
      (a < b ? s : v)++;
      if (m.beyond(i, q, cutoff)) continue;
      m.evaluate(i, q, od);
      if (od.distance < cutoff) out.push_back(od);
    }
  } else if (m.useTree()) {
    m.gather(q, std::max(cutoff, 0.0));
    for (const std::size_t i : m.candidates) {
      if (m.beyond(i, q, cutoff)) continue;
      m.evaluate(i, q, od);
      if (od.distance < cutoff) out.push_back(od);
    }
  } else {
    for (std::size_t i = 0; i < m.bodies.size(); ++i) {
      if (m.beyond(i, q, cutoff)) continue;
      m.evaluate(i, q, od);
      if (od.distance < cutoff) out.push_back(od);
    }
  }
  add_map();
}

double SceneDistance::minDistance(const Eigen::Vector3d& p, double t,
                                  ObstacleDistance* nearest) const {
  Impl& m = *impl_;
  const Eigen::Vector3d q(p.x(), p.y(), m.dim == 2 ? 0.0 : p.z());
  ObstacleDistance best, od;
  best.distance = std::numeric_limits<double>::infinity();
  if (m.map) {
    // The map first: its distance is a tight bound that lets beyond() skip most obstacles. Ties
    // go to the obstacles (strict < below), as the map has the highest index.
    Eigen::Vector2d g;
    best.obstacle = m.bodies.size();
    best.distance = m.map->signedDistance(q.head<2>(), &g);
    best.gradient << g, 0.0;
  }
  const ObstacleDistance from_map = best;
  if (m.bodies.empty()) {
    if (nearest) *nearest = best;
    return best.distance;
  }
  if (m.options.narrowphase == SceneDistanceOptions::Narrowphase::Exact) {
    m.nearestScan(scene_, q, t, best);
    if (nearest) *nearest = best;
    return best.distance;
  }
  m.ensurePoses(scene_, t);
  // Strict < and ascending index order: ties go to the lowest index in both modes.
  auto consider = [&](std::size_t i) {
    if (m.beyond(i, q, best.distance)) return;  // cannot be strictly below the best so far
    m.evaluate(i, q, od);
    if (od.distance < best.distance) best = od;
  };
  if (m.bodies.size() > kMinDistanceTreeAbove && m.useTree()) {
    // Growing radius: every obstacle outside the gathered set is farther than `radius`, so once
    // the best candidate is within it, it is the global minimum.
    for (double radius = kMinDistanceInitialRadius;; radius *= 4.0) {
      m.gather(q, radius);
      best = from_map;
      for (const std::size_t i : m.candidates) consider(i);
      if (best.distance <= radius || m.candidates.size() == m.bodies.size()) break;
    }
  } else {
    for (std::size_t i = 0; i < m.bodies.size(); ++i) consider(i);
  }
  if (nearest) *nearest = best;
  return best.distance;
}

}  // namespace posh::scene
