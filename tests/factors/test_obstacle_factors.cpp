// Obstacle hinge factors (ObstacleFactor<D>, InterpolatedObstacleFactor<D>) against a REAL
// scene::SceneDistance over scenes built in code:
//  - analytic Jacobians vs central finite differences at random states near, at and inside the
//    obstacles (points within kKinkMargin of a kink of the error — the surface, an inner medial
//    axis, a box corner region's edge, the hinge's own cut-off — are skipped, d is not C^1 there);
//  - error values vs (r + eps - d) / sigma with d from independent analytic geometry written here
//    in world coordinates (not the library's local-frame routines), one row per obstacle within
//    the cut-off, in obstacle order;
//  - zero rows when every obstacle is beyond the cut-off;
//  - time-aware queries: the factor's time offset (plus tau) shifts the queried time;
//  - prediction growth: the margin widens with the factor's time offset, capped, with
//    finite-difference Jacobians still matching.

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include "posh/factors/ObstacleFactors.h"
#include "posh/gp/GpMath.h"
#include "posh/scene/DynamicScene.h"
#include "posh/scene/Scene.h"
#include "posh/scene/SceneDistance.h"

namespace {

using namespace posh;
using factors::InterpolatedObstacleFactor;
using factors::ObstacleFactor;
using factors::ObstacleQuery;
using scene::Vec3;

constexpr double kInf = std::numeric_limits<double>::infinity();
// Finite-difference step and the distance from any kink a point must keep to be checked.
constexpr double kStep = 1e-6;
constexpr double kKinkMargin = 1e-4;

// ---- independent analytic distances (world frame) --------------------------------------------

/// Signed distance and its distance to the nearest kink of d (surface or medial axis).
struct Ref {
  double d = kInf;
  double kink = kInf;
};

Ref refBall(const Vec3& p, const Vec3& c, double r) {
  const double n = (p - c).norm();
  Ref ref;
  ref.d = n - r;
  // The surface is smooth for a ball; only the centre is a kink (gradient undefined).
  ref.kink = n;
  return ref;
}

/// Oriented box (columns of R = box axes, full sizes `size`, `dims` axes used: 2 or 3).
Ref refBox(const Vec3& p, const Vec3& c, const Eigen::Matrix3d& R, const Vec3& size, int dims) {
  Vec3 nearest = c;
  bool inside = true;
  std::vector<double> depths;
  for (int i = 0; i < dims; ++i) {
    const Vec3 u = R.col(i);
    const double l = (p - c).dot(u), h = 0.5 * size[i];
    nearest += std::clamp(l, -h, h) * u;
    if (std::abs(l) > h) inside = false;
    depths.push_back(h - l);
    depths.push_back(h + l);
  }
  std::sort(depths.begin(), depths.end());
  // Outside a convex set d is C^1 (only the surface is a kink); inside, the medial axis where
  // two faces are equally deep is one too.
  Ref ref;
  ref.d = inside ? -depths[0] : (p - nearest).norm();
  ref.kink = std::abs(ref.d);
  if (inside) ref.kink = std::min(ref.kink, depths[1] - depths[0]);
  return ref;
}

/// Convex polygon, world vertices counter-clockwise.
Ref refPolygon(const Vec3& p3, const std::vector<Eigen::Vector2d>& v) {
  const Eigen::Vector2d p = p3.head<2>();
  bool inside = true;
  double boundary = kInf;
  std::vector<double> depths;
  for (std::size_t k = 0; k < v.size(); ++k) {
    const Eigen::Vector2d a = v[k], b = v[(k + 1) % v.size()];
    const Eigen::Vector2d e = b - a;
    const double t = std::clamp((p - a).dot(e) / e.squaredNorm(), 0.0, 1.0);
    boundary = std::min(boundary, (p - (a + t * e)).norm());
    const double cross = e.x() * (p - a).y() - e.y() * (p - a).x();
    if (cross < 0.0) inside = false;
    depths.push_back(cross / e.norm());
  }
  Ref ref;
  ref.d = inside ? -boundary : boundary;
  ref.kink = std::abs(ref.d);
  if (inside) {
    std::sort(depths.begin(), depths.end());
    ref.kink = std::min(ref.kink, depths[1] - depths[0]);
  }
  return ref;
}

// ---- scenes built in code ----------------------------------------------------------------------

scene::Scene baseScene(int dim) {
  scene::Scene s;
  s.name = "obstacle_factor_test";
  s.workspace.dimension = dim;
  s.workspace.lower = Vec3(-20, -20, dim == 3 ? -20 : 0);
  s.workspace.upper = Vec3(20, 20, dim == 3 ? 20 : 0);
  s.robot.radius = 0.5;
  s.start = Vec3(-19, 0, 0);
  s.goal = Vec3(19, 0, 0);
  s.horizon.duration = 10.0;
  s.horizon.dt = 0.5;
  return s;
}

Eigen::Matrix3d rotZ(double a) {
  return Eigen::AngleAxisd(a, Vec3::UnitZ()).toRotationMatrix();
}

/// An obstacle of a test scene together with its independent reference distance.
struct TestScene {
  std::shared_ptr<scene::DynamicScene> dyn;
  std::vector<std::function<Ref(const Vec3&)>> refs;  // one per obstacle, same order
  Vec3 lo, hi;                                        // sampling box around the obstacles
};

// 2D: a circle, a rotated box and a convex pentagon, spaced so that several can be within the
// cut-off of one point (between the circle and the box).
TestScene scene2D() {
  scene::Scene s = baseScene(2);
  TestScene t;
  {
    scene::Obstacle o;
    o.name = "circle";
    o.shape.kind = scene::ShapeKind::Circle;
    o.shape.radius = 1.2;
    o.center = Vec3(0, 0, 0);
    s.obstacles.push_back(o);
    t.refs.push_back([c = o.center, r = o.shape.radius](const Vec3& p) {
      return refBall(Vec3(p.x(), p.y(), 0), c, r);
    });
  }
  {
    scene::Obstacle o;
    o.name = "box";
    o.shape.kind = scene::ShapeKind::Box2D;
    o.shape.size = Vec3(2.5, 1.0, 0);
    o.center = Vec3(2.9, 0.4, 0);
    o.rotation = rotZ(0.6);
    s.obstacles.push_back(o);
    t.refs.push_back([c = o.center, R = o.rotation, sz = o.shape.size](const Vec3& p) {
      return refBox(Vec3(p.x(), p.y(), 0), c, R, sz, 2);
    });
  }
  {
    const std::vector<Eigen::Vector2d> world = {
        {0.0, 2.6}, {1.6, 2.9}, {1.9, 4.2}, {0.7, 5.0}, {-0.4, 4.0}};
    scene::Obstacle o;
    o.name = "pentagon";
    o.shape.kind = scene::ShapeKind::Polygon;
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
    for (const auto& v : world) centroid += v;
    centroid /= static_cast<double>(world.size());
    for (const auto& v : world) o.shape.vertices.push_back(v - centroid);
    o.center = Vec3(centroid.x(), centroid.y(), 0);
    s.obstacles.push_back(o);
    t.refs.push_back([world](const Vec3& p) { return refPolygon(p, world); });
  }
  t.dyn = std::make_shared<scene::DynamicScene>(std::make_shared<const scene::Scene>(s));
  t.lo = Vec3(-2.5, -2.5, 0);
  t.hi = Vec3(5.5, 6.0, 0);
  return t;
}

// 3D: a sphere and a box rotated about all three axes.
TestScene scene3D() {
  scene::Scene s = baseScene(3);
  TestScene t;
  {
    scene::Obstacle o;
    o.name = "sphere";
    o.shape.kind = scene::ShapeKind::Sphere;
    o.shape.radius = 1.1;
    o.center = Vec3(0, 0, 0);
    s.obstacles.push_back(o);
    t.refs.push_back(
        [c = o.center, r = o.shape.radius](const Vec3& p) { return refBall(p, c, r); });
  }
  {
    scene::Obstacle o;
    o.name = "box";
    o.shape.kind = scene::ShapeKind::Box3D;
    o.shape.size = Vec3(2.0, 1.2, 0.9);
    o.center = Vec3(2.6, 0.5, -0.3);
    o.rotation = (Eigen::AngleAxisd(0.7, Vec3::UnitZ()) * Eigen::AngleAxisd(-0.4, Vec3::UnitY()) *
                  Eigen::AngleAxisd(0.3, Vec3::UnitX()))
                     .toRotationMatrix();
    s.obstacles.push_back(o);
    t.refs.push_back([c = o.center, R = o.rotation, sz = o.shape.size](const Vec3& p) {
      return refBox(p, c, R, sz, 3);
    });
  }
  t.dyn = std::make_shared<scene::DynamicScene>(std::make_shared<const scene::Scene>(s));
  t.lo = Vec3(-2.5, -2.5, -2.5);
  t.hi = Vec3(5.0, 3.0, 2.5);
  return t;
}

template <int D>
TestScene makeScene() {
  return D == 2 ? scene2D() : scene3D();
}

// ---- evaluation helpers ------------------------------------------------------------------------

/// Error and (optionally) Jacobian blocks of `f` at the states xs (each 2D entries).
struct Evaluation {
  Eigen::VectorXd e;
  std::vector<Eigen::MatrixXd> J;  // one rows x 2D block per key
};

Evaluation evaluate(const solver::Factor& f, const std::vector<Eigen::VectorXd>& xs,
                    bool jacobians) {
  const int n = static_cast<int>(xs[0].size());
  std::vector<const double*> xp;
  for (const auto& x : xs) xp.push_back(x.data());
  std::vector<std::vector<double>> jb(xs.size(), std::vector<double>(f.maxRows() * n, 0.0));
  std::vector<double*> jp;
  for (auto& b : jb) jp.push_back(b.data());
  std::vector<double> e(f.maxRows(), 0.0);
  const int rows = f.evaluate(xp.data(), n, e.data(), jacobians ? jp.data() : nullptr);
  Evaluation out;
  out.e = Eigen::Map<const Eigen::VectorXd>(e.data(), rows);
  if (jacobians) {
    for (auto& b : jb) {
      out.J.push_back(
          Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
              b.data(), rows, n));
    }
  }
  return out;
}

/// Central finite differences of the error, per key; empty if the row count changed.
bool numericJacobians(const solver::Factor& f, const std::vector<Eigen::VectorXd>& xs, int rows,
                      std::vector<Eigen::MatrixXd>& out) {
  out.clear();
  for (std::size_t k = 0; k < xs.size(); ++k) {
    const int n = static_cast<int>(xs[k].size());
    Eigen::MatrixXd J(rows, n);
    for (int c = 0; c < n; ++c) {
      auto xp = xs, xm = xs;
      xp[k][c] += kStep;
      xm[k][c] -= kStep;
      const Eigen::VectorXd ep = evaluate(f, xp, false).e;
      const Eigen::VectorXd em = evaluate(f, xm, false).e;
      if (ep.size() != rows || em.size() != rows) return false;
      J.col(c) = (ep - em) / (2.0 * kStep);
    }
    out.push_back(J);
  }
  return true;
}

/// Where a point stands w.r.t. the obstacles of a test scene.
struct Classification {
  std::vector<double> expected;  // (cutoff - d) / sigma of every obstacle within the cut-off
  bool near_kink = false;        // within kKinkMargin of a kink of d or of the hinge
  bool inside = false;           // inside some obstacle
};

Classification classify(const TestScene& ts, const Vec3& p, const ObstacleQuery& q) {
  Classification c;
  for (const auto& ref_of : ts.refs) {
    const Ref r = ref_of(p);
    if (r.kink < kKinkMargin || std::abs(r.d - q.cutoff()) < kKinkMargin) c.near_kink = true;
    if (r.d < 0.0) c.inside = true;
    if (r.d < q.cutoff()) c.expected.push_back((q.cutoff() - r.d) / q.sigma);
  }
  return c;
}

/// Independent GP interpolation: cubic Hermite per axis with s = tau / dt.
template <int D>
Vec3 hermite(const Eigen::VectorXd& xi, const Eigen::VectorXd& xj, double tau, double dt) {
  const double s = tau / dt, s2 = s * s, s3 = s2 * s;
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2,
               h11 = s3 - s2;
  Vec3 p = Vec3::Zero();
  for (int a = 0; a < D; ++a)
    p[a] = h00 * xi[a] + h10 * dt * xi[D + a] + h01 * xj[a] + h11 * dt * xj[D + a];
  return p;
}

template <typename T>
class ObstacleFactorTest : public ::testing::Test {};
struct Dim2 {
  static constexpr int D = 2;
};
struct Dim3 {
  static constexpr int D = 3;
};
using Dims = ::testing::Types<Dim2, Dim3>;
TYPED_TEST_SUITE(ObstacleFactorTest, Dims);

std::shared_ptr<ObstacleQuery> makeQuery(const distance::DistanceSource& source) {
  auto q = std::make_shared<ObstacleQuery>();
  q->source = &source;
  q->robot_radius = 0.5;
  q->safety_distance = 0.4;
  q->sigma = 0.1;
  return q;
}

void expectMatrixNear(const Eigen::MatrixXd& numeric, const Eigen::MatrixXd& analytic,
                      const char* what) {
  ASSERT_EQ(numeric.rows(), analytic.rows()) << what;
  const double scale = 1.0 + analytic.cwiseAbs().maxCoeff();
  EXPECT_LT((numeric - analytic).cwiseAbs().maxCoeff(), 1e-5 * scale) << what << "\nnumeric\n"
                                                                      << numeric << "\nanalytic\n"
                                                                      << analytic;
}

// ---- tests -----------------------------------------------------------------------------------

TYPED_TEST(ObstacleFactorTest, SupportStateHingeMatchesAnalyticDistanceAndFiniteDifferences) {
  constexpr int D = TypeParam::D;
  const TestScene ts = makeScene<D>();
  const scene::SceneDistance distance(*ts.dyn);
  const auto query = makeQuery(distance);
  const int obstacles = static_cast<int>(ts.refs.size());
  const ObstacleFactor<D> f(3, query, 0.0, obstacles);
  EXPECT_EQ(f.maxRows(), obstacles);

  std::mt19937_64 rng(11 + D);
  std::uniform_real_distribution<double> u(0.0, 1.0), v(-2.0, 2.0);
  int checked = 0, active = 0, inside = 0, multi = 0, skipped = 0;
  for (int trial = 0; trial < 4000 && (checked < 400 || inside < 40 || multi < 10); ++trial) {
    Eigen::VectorXd x(2 * D);
    Vec3 p = Vec3::Zero();
    for (int a = 0; a < D; ++a) p[a] = ts.lo[a] + u(rng) * (ts.hi[a] - ts.lo[a]);
    x << p.head<D>(), Eigen::Matrix<double, D, 1>::NullaryExpr([&] { return v(rng); });
    const Classification c = classify(ts, p, *query);
    if (c.near_kink) {
      ++skipped;
      continue;
    }
    const Evaluation ev = evaluate(f, {x}, true);
    // Error values: one row per obstacle within the cut-off, in obstacle order.
    ASSERT_EQ(ev.e.size(), static_cast<Eigen::Index>(c.expected.size())) << p.transpose();
    for (std::size_t r = 0; r < c.expected.size(); ++r)
      EXPECT_NEAR(ev.e[r], c.expected[r], 1e-9) << "row " << r << " at " << p.transpose();
    if (ev.e.size() == 0) continue;
    // Velocity columns are exactly zero; position columns are -grad d / sigma.
    EXPECT_EQ(ev.J[0].rightCols(D).cwiseAbs().maxCoeff(), 0.0);
    for (int r = 0; r < ev.e.size(); ++r)
      EXPECT_NEAR(ev.J[0].row(r).head(D).norm(), 1.0 / query->sigma, 1e-9);
    std::vector<Eigen::MatrixXd> numeric;
    ASSERT_TRUE(numericJacobians(f, {x}, static_cast<int>(ev.e.size()), numeric));
    expectMatrixNear(numeric[0], ev.J[0], "d e / d x");
    ++checked;
    ++active;
    inside += c.inside ? 1 : 0;
    multi += ev.e.size() > 1 ? 1 : 0;
  }
  EXPECT_GE(active, 400);
  EXPECT_GE(inside, 40);
  EXPECT_GE(multi, 10);
  EXPECT_LT(skipped, checked);  // the kink filter must not hide most of the domain
}

TYPED_TEST(ObstacleFactorTest, InterpolatedHingeMatchesAnalyticDistanceAndFiniteDifferences) {
  constexpr int D = TypeParam::D;
  const TestScene ts = makeScene<D>();
  const scene::SceneDistance distance(*ts.dyn);
  const auto query = makeQuery(distance);
  const int obstacles = static_cast<int>(ts.refs.size());
  const double dt = 0.5;

  std::mt19937_64 rng(29 + D);
  std::uniform_real_distribution<double> u(0.0, 1.0), v(-3.0, 3.0), jitter(-0.6, 0.6);
  for (const double tau : {dt / 6.0, dt / 2.0, 5.0 * dt / 6.0}) {
    const InterpolatedObstacleFactor<D> f(4, 9, query, tau, dt, 0.0, obstacles);
    int checked = 0, inside = 0;
    for (int trial = 0; trial < 6000 && (checked < 150 || inside < 15); ++trial) {
      // x_i anywhere near the obstacles, x_j roughly where x_i's velocity takes it.
      Eigen::VectorXd xi(2 * D), xj(2 * D);
      for (int a = 0; a < D; ++a) xi[a] = ts.lo[a] + u(rng) * (ts.hi[a] - ts.lo[a]);
      for (int a = 0; a < D; ++a) xi[D + a] = v(rng);
      for (int a = 0; a < D; ++a) xj[a] = xi[a] + dt * xi[D + a] + jitter(rng);
      for (int a = 0; a < D; ++a) xj[D + a] = v(rng);
      const Vec3 p = hermite<D>(xi, xj, tau, dt);
      const Classification c = classify(ts, p, *query);
      if (c.near_kink) continue;
      const Evaluation ev = evaluate(f, {xi, xj}, true);
      ASSERT_EQ(ev.e.size(), static_cast<Eigen::Index>(c.expected.size())) << p.transpose();
      for (std::size_t r = 0; r < c.expected.size(); ++r)
        EXPECT_NEAR(ev.e[r], c.expected[r], 1e-9) << "tau " << tau << " at " << p.transpose();
      if (ev.e.size() == 0) continue;
      std::vector<Eigen::MatrixXd> numeric;
      ASSERT_TRUE(numericJacobians(f, {xi, xj}, static_cast<int>(ev.e.size()), numeric));
      expectMatrixNear(numeric[0], ev.J[0], "d e / d x_i");
      expectMatrixNear(numeric[1], ev.J[1], "d e / d x_j");
      ++checked;
      inside += c.inside ? 1 : 0;
    }
    EXPECT_GE(checked, 150) << "tau " << tau;
    EXPECT_GE(inside, 15) << "tau " << tau;
  }
}

// A graph's edges share one interpolator per tau: a factor built on a shared one is the factor
// built from (tau, dt), to the bit, and a missing interpolator is an error, not a crash.
TYPED_TEST(ObstacleFactorTest, InterpolatedHingeOnASharedInterpolatorEqualsAFreshOne) {
  constexpr int D = TypeParam::D;
  const TestScene ts = makeScene<D>();
  const scene::SceneDistance distance(*ts.dyn);
  const auto query = makeQuery(distance);
  const int obstacles = static_cast<int>(ts.refs.size());
  const double tau = 0.2, dt = 0.5;
  const auto shared = std::make_shared<const gp::GpInterpolator<D>>(tau, dt);
  const InterpolatedObstacleFactor<D> on_shared(4, 9, query, shared, 0.0, obstacles);
  const InterpolatedObstacleFactor<D> other_edge(7, 8, query, shared, 0.0, obstacles);
  const InterpolatedObstacleFactor<D> fresh(4, 9, query, tau, dt, 0.0, obstacles);
  EXPECT_EQ(&on_shared.interpolator(), &other_edge.interpolator());
  EXPECT_EQ(on_shared.pointTimeOffset(), fresh.pointTimeOffset());

  std::mt19937_64 rng(41 + D);
  std::uniform_real_distribution<double> u(0.0, 1.0), v(-3.0, 3.0);
  int with_rows = 0;
  for (int trial = 0; trial < 400; ++trial) {
    Eigen::VectorXd xi(2 * D), xj(2 * D);
    for (int a = 0; a < D; ++a) xi[a] = ts.lo[a] + u(rng) * (ts.hi[a] - ts.lo[a]);
    for (int a = 0; a < D; ++a) xj[a] = ts.lo[a] + u(rng) * (ts.hi[a] - ts.lo[a]);
    for (int a = D; a < 2 * D; ++a) xi[a] = v(rng), xj[a] = v(rng);
    const Evaluation ea = evaluate(on_shared, {xi, xj}, true);
    const Evaluation ef = evaluate(fresh, {xi, xj}, true);
    ASSERT_EQ(ea.e, ef.e);
    ASSERT_EQ(ea.J.size(), ef.J.size());
    for (std::size_t k = 0; k < ea.J.size(); ++k) ASSERT_EQ(ea.J[k], ef.J[k]);
    with_rows += ea.e.size() > 0 ? 1 : 0;
  }
  EXPECT_GE(with_rows, 20);  // the comparison saw hinge rows, not only empty answers
  EXPECT_THROW(InterpolatedObstacleFactor<D>(1, 2, query, nullptr, 0.0, obstacles),
               std::invalid_argument);
}

TYPED_TEST(ObstacleFactorTest, NoRowsWhenEveryObstacleIsBeyondTheCutoff) {
  constexpr int D = TypeParam::D;
  const TestScene ts = makeScene<D>();
  const scene::SceneDistance distance(*ts.dyn);
  const auto query = makeQuery(distance);
  const int obstacles = static_cast<int>(ts.refs.size());
  const ObstacleFactor<D> node(1, query, 0.0, obstacles);
  const InterpolatedObstacleFactor<D> edge(1, 2, query, 0.25, 0.5, 0.0, obstacles);

  std::mt19937_64 rng(5 + D);
  std::uniform_real_distribution<double> u(-15.0, 15.0);
  int far = 0;
  for (int trial = 0; trial < 2000 && far < 200; ++trial) {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(2 * D);
    for (int a = 0; a < D; ++a) x[a] = u(rng);
    Vec3 p = Vec3::Zero();
    p.head<D>() = x.head<D>();
    double nearest = kInf;
    for (const auto& ref_of : ts.refs) nearest = std::min(nearest, ref_of(p).d);
    if (nearest < query->cutoff() + kKinkMargin) continue;
    ++far;
    EXPECT_EQ(evaluate(node, {x}, true).e.size(), 0) << p.transpose();
    // A stationary pair (v = 0, same position) interpolates to that position at every tau.
    EXPECT_EQ(evaluate(edge, {x, x}, true).e.size(), 0) << p.transpose();
  }
  EXPECT_GE(far, 200);
  // Just outside, then just inside the cut-off of the first obstacle (a ball / disc of radius r
  // at the origin; the others are far from the negative x axis).
  const double r = -ts.refs[0](Vec3::Zero()).d;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(2 * D);
  x[0] = -(r + query->cutoff()) - 1e-3;
  EXPECT_EQ(evaluate(node, {x}, false).e.size(), 0);
  x[0] += 2e-3;
  ASSERT_EQ(evaluate(node, {x}, false).e.size(), 1);
  EXPECT_NEAR(evaluate(node, {x}, false).e[0], 1e-3 / query->sigma, 1e-9);
}

// A DistanceSource that records the time it was queried at and reports one obstacle at a
// distance that depends on that time, so time shifts are visible in the error too.
class RecordingSource final : public distance::DistanceSource {
 public:
  explicit RecordingSource(int dim) : dim_(dim) {}
  void distances(const Eigen::Vector3d& /*p*/, double cutoff, double t,
                 std::vector<distance::ObstacleDistance>& out) const override {
    out.clear();
    last_time = t;
    distance::ObstacleDistance od;
    od.distance = 0.01 * t;
    if (od.distance < cutoff) out.push_back(od);
  }
  double minDistance(const Eigen::Vector3d& /*p*/, double t,
                     distance::ObstacleDistance* nearest) const override {
    last_time = t;
    if (nearest) *nearest = {};
    return 0.01 * t;
  }
  int dimension() const override { return dim_; }
  mutable double last_time = std::numeric_limits<double>::quiet_NaN();

 private:
  int dim_;
};

TYPED_TEST(ObstacleFactorTest, TimeAwareQueriesShiftTheQueriedTimeByTheFactorOffset) {
  constexpr int D = TypeParam::D;
  const RecordingSource source(D);
  auto query = std::make_shared<ObstacleQuery>();
  query->source = &source;
  query->time = 2.0;
  const double dt = 0.5, tau = 0.125;
  ObstacleFactor<D> node(1, query, 1.5, 1);
  InterpolatedObstacleFactor<D> edge(1, 2, query, tau, dt, 1.0, 1);
  const Eigen::VectorXd x = Eigen::VectorXd::Zero(2 * D);

  // Paper mode: every factor sees the scene at the graph's time.
  query->time_aware = false;
  evaluate(node, {x}, true);
  EXPECT_DOUBLE_EQ(source.last_time, 2.0);
  evaluate(edge, {x, x}, true);
  EXPECT_DOUBLE_EQ(source.last_time, 2.0);

  // Time-aware: the node at its offset, the interpolated point at offset + tau.
  query->time_aware = true;
  const Evaluation en = evaluate(node, {x}, false);
  EXPECT_DOUBLE_EQ(source.last_time, 3.5);
  ASSERT_EQ(en.e.size(), 1);
  EXPECT_NEAR(en.e[0], (query->cutoff() - 0.035) / query->sigma, 1e-12);
  evaluate(edge, {x, x}, false);
  EXPECT_DOUBLE_EQ(source.last_time, 2.0 + 1.0 + tau);
  // After the root moved, the owner retargets offsets and the graph time.
  node.setTimeOffset(0.5);
  edge.setTimeOffset(0.0);
  query->time = 4.0;
  evaluate(node, {x}, false);
  EXPECT_DOUBLE_EQ(source.last_time, 4.5);
  evaluate(edge, {x, x}, false);
  EXPECT_DOUBLE_EQ(source.last_time, 4.0 + tau);
}

TYPED_TEST(ObstacleFactorTest, TimeAwareQueriesSeeMovingObstaclesWhereTheyWillBe) {
  constexpr int D = TypeParam::D;
  // One disc / ball of radius 1 sliding along +x at 1 m/s from the origin.
  scene::Scene s = baseScene(D);
  scene::Obstacle o;
  o.name = "mover";
  o.shape.kind = D == 2 ? scene::ShapeKind::Circle : scene::ShapeKind::Sphere;
  o.shape.radius = 1.0;
  o.motion.kind = scene::MotionKind::Bounce;
  o.motion.velocity = Vec3(1.0, 0, 0);
  o.motion.lower = Vec3(-19, -19, D == 3 ? -19 : 0);
  o.motion.upper = Vec3(19, 19, D == 3 ? 19 : 0);
  s.obstacles.push_back(o);
  const scene::DynamicScene dyn(std::make_shared<const scene::Scene>(s));
  const scene::SceneDistance distance(dyn);
  auto query = makeQuery(distance);
  query->time = 1.0;
  // Robot at (3, 0.5): 1.5 s after t = 1 the disc centre is at x = 2.5.
  Eigen::VectorXd x = Eigen::VectorXd::Zero(2 * D);
  x[0] = 3.0;
  x[1] = 0.5;
  const ObstacleFactor<D> f(1, query, 1.5, 1);
  auto expected = [&](double t) {
    const Ref r = refBall(Vec3(3.0, 0.5, 0), Vec3(t, 0, 0), 1.0);
    return (query->cutoff() - r.d) / query->sigma;
  };
  query->time_aware = false;  // sees the disc at x = 1: d = sqrt(4.25) - 1 > cut-off 0.9
  EXPECT_EQ(evaluate(f, {x}, false).e.size(), 0);
  query->time_aware = true;  // sees it at x = 2.5
  const Evaluation ev = evaluate(f, {x}, true);
  ASSERT_EQ(ev.e.size(), 1);
  EXPECT_NEAR(ev.e[0], expected(2.5), 1e-9);
  std::vector<Eigen::MatrixXd> numeric;
  ASSERT_TRUE(numericJacobians(f, {x}, 1, numeric));
  expectMatrixNear(numeric[0], ev.J[0], "time-aware d e / d x");
}

TYPED_TEST(ObstacleFactorTest, PredictionGrowthWidensTheMarginWithLookAheadUpToItsCap) {
  constexpr int D = TypeParam::D;
  // A static disc / ball of radius 1 at the origin; the robot point 2.5 m away on +x, so
  // d = 1.5: beyond the plain cut-off r + eps = 0.9, within it once the margin has grown.
  scene::Scene s = baseScene(D);
  scene::Obstacle o;
  o.name = "still";
  o.shape.kind = D == 2 ? scene::ShapeKind::Circle : scene::ShapeKind::Sphere;
  o.shape.radius = 1.0;
  s.obstacles.push_back(o);
  const scene::DynamicScene dyn(std::make_shared<const scene::Scene>(s));
  const scene::SceneDistance distance(dyn);
  auto query = makeQuery(distance);
  query->time_aware = true;
  query->growth = 0.25;     // [m/s]
  query->growth_cap = 1.0;  // [m]
  Eigen::VectorXd x = Eigen::VectorXd::Zero(2 * D);
  x[0] = 2.5;
  x[1] = 0.1;  // off the axis, so every gradient component is exercised
  const double d = refBall(Vec3(2.5, 0.1, 0), Vec3::Zero(), 1.0).d;
  const double plain = query->cutoff();
  ASSERT_GT(d, plain);
  // At the root (offset 0) and soon after it the margin is the plain one: no rows.
  EXPECT_EQ(evaluate(ObstacleFactor<D>(1, query, 0.0, 1), {x}, false).e.size(), 0);
  EXPECT_EQ(evaluate(ObstacleFactor<D>(1, query, 1.0, 1), {x}, false).e.size(), 0);
  // Offset s: cut-off plain + 0.25 s until the cap of 1 m (s = 4 s).
  for (const double offset : {3.0, 3.5, 6.0, 12.0}) {
    const double cutoff = plain + std::min(0.25 * offset, 1.0);
    const ObstacleFactor<D> node(1, query, offset, 1);
    const Evaluation ev = evaluate(node, {x}, true);
    ASSERT_EQ(ev.e.size(), 1) << "offset " << offset;
    EXPECT_NEAR(ev.e[0], (cutoff - d) / query->sigma, 1e-9) << "offset " << offset;
    std::vector<Eigen::MatrixXd> numeric;
    ASSERT_TRUE(numericJacobians(node, {x}, 1, numeric));
    expectMatrixNear(numeric[0], ev.J[0], "grown hinge d e / d x");
  }
  // The interpolated hinge grows with offset + tau: at offset 2.5 and tau 0.5 it is at 3 s.
  const InterpolatedObstacleFactor<D> edge(1, 2, query, 0.5, 1.0, 2.5, 1);
  const Evaluation ee = evaluate(edge, {x, x}, true);
  ASSERT_EQ(ee.e.size(), 1);
  EXPECT_NEAR(ee.e[0], (plain + 0.75 - d) / query->sigma, 1e-9);
  Eigen::VectorXd xv = x;
  xv[D] = 0.2;  // a moving pair, so the interpolation gains matter
  Eigen::VectorXd xw = x;
  xw[0] += 0.2;
  xw[D] = 0.1;
  const Evaluation em = evaluate(edge, {xv, xw}, true);
  ASSERT_EQ(em.e.size(), 1);
  std::vector<Eigen::MatrixXd> numeric;
  ASSERT_TRUE(numericJacobians(edge, {xv, xw}, 1, numeric));
  expectMatrixNear(numeric[0], em.J[0], "grown interpolated hinge d e / d x_i");
  expectMatrixNear(numeric[1], em.J[1], "grown interpolated hinge d e / d x_j");
  // The cost the best-path search reads agrees with the rows.
  const double* xs[1] = {x.data()};
  const ObstacleFactor<D> far(1, query, 12.0, 1);
  const double e = (plain + 1.0 - d) / query->sigma;
  EXPECT_NEAR(far.evaluateCost(xs).cost, 0.5 * e * e, 1e-9);
  EXPECT_DOUBLE_EQ(query->maxCutoff(), plain + 1.0);
}

TYPED_TEST(ObstacleFactorTest, StaticDistanceBoundSeesOnlyObstaclesThatNeverMove) {
  constexpr int D = TypeParam::D;
  // A mover of radius 1 at the origin (sliding along +y) and a still disc / ball of radius 1 at
  // x = 3. The point (1.6, 0): 0.6 from the mover, 0.4 from the still one; cut-off 0.9.
  const auto disc = [](const char* name, const Vec3& centre) {
    scene::Obstacle o;
    o.name = name;
    o.shape.kind = D == 2 ? scene::ShapeKind::Circle : scene::ShapeKind::Sphere;
    o.shape.radius = 1.0;
    o.center = centre;
    return o;
  };
  scene::Scene moving_only = baseScene(D);
  scene::Obstacle mover = disc("mover", Vec3::Zero());
  mover.motion.kind = scene::MotionKind::Bounce;
  mover.motion.velocity = Vec3(0, 1.0, 0);
  mover.motion.lower = Vec3(-19, -19, D == 3 ? -19 : 0);
  mover.motion.upper = Vec3(19, 19, D == 3 ? 19 : 0);
  moving_only.obstacles.push_back(mover);
  scene::Scene both = moving_only;
  both.obstacles.push_back(disc("still", Vec3(3, 0, 0)));

  Eigen::VectorXd x = Eigen::VectorXd::Zero(2 * D);
  x[0] = 1.6;
  const double* xs[1] = {x.data()};
  {
    const scene::DynamicScene dyn(std::make_shared<const scene::Scene>(both));
    const scene::SceneDistance distance(dyn);
    EXPECT_TRUE(distance.hasStaticObstacles());
    EXPECT_FALSE(distance.isStatic(0));
    EXPECT_TRUE(distance.isStatic(1));
    const auto query = makeQuery(distance);
    const factors::HingeCost h = ObstacleFactor<D>(1, query, 0.0, 2).evaluateCost(xs);
    EXPECT_NEAR(h.min_distance, 0.4, 1e-9);
    EXPECT_NEAR(h.static_distance_bound, 0.4, 1e-9);
    // Far from the still one: nothing static within the cut-off, so the cut-off is the bound.
    Eigen::VectorXd away = x;
    away[0] = -1.6;
    const double* as[1] = {away.data()};
    const factors::HingeCost far = ObstacleFactor<D>(1, query, 0.0, 2).evaluateCost(as);
    EXPECT_NEAR(far.min_distance, 0.6, 1e-9);
    EXPECT_DOUBLE_EQ(far.static_distance_bound, query->cutoff());
  }
  {
    // Nothing static in the scene: no bound at all, wherever the point is.
    const scene::DynamicScene dyn(std::make_shared<const scene::Scene>(moving_only));
    const scene::SceneDistance distance(dyn);
    EXPECT_FALSE(distance.hasStaticObstacles());
    const auto query = makeQuery(distance);
    const factors::HingeCost h = ObstacleFactor<D>(1, query, 0.0, 2).evaluateCost(xs);
    EXPECT_NEAR(h.min_distance, 0.6, 1e-9);
    EXPECT_EQ(h.static_distance_bound, std::numeric_limits<double>::infinity());
  }
}

}  // namespace
