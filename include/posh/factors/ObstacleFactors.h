#pragma once
/// @file
/// Obstacle hinge factors of GPMP2 (docs/design.md §3): for a robot sphere of radius r and safety
/// distance eps, one row per obstacle within the cut-off r + eps + g(s),
///   e = (r + eps + g(s) - d(p)) / sigma_obs,   de/dp = -grad d(p)^T / sigma_obs,
/// where g(s) = min(growth * s, growth_cap) widens the margin with the hinge point's time s after
/// the graph's root: a predicted obstacle is less certain the further ahead it is (0 by default,
/// the paper's constant margin). g depends on the factor's fixed time, not on the state, so the
/// Jacobian is unchanged.
/// at a support state (ObstacleFactor) or at a GP-interpolated point between two support states
/// (InterpolatedObstacleFactor, chain rule through the constant Lambda/Psi position rows).
///
/// Distances come from a distance::DistanceSource through a shared ObstacleQuery, which the owner
/// (the planner) retargets between solves: a new time after the scene advanced, another source.
/// Evaluation is allocation-free after the first call per thread (a thread-local scratch buffer)
/// but inherits the thread-safety of the DistanceSource (SceneDistance: one per thread).

#include <algorithm>
#include <limits>
#include <memory>
#include <stdexcept>
#include <vector>

#include "posh/distance/DistanceSource.h"
#include "posh/gp/GpMath.h"
#include "posh/solver/Factor.h"

namespace posh::factors {

/// What every obstacle factor of one graph shares. Owned by the planner; factors keep a
/// shared_ptr to it and read it at every evaluation.
struct ObstacleQuery {
  const distance::DistanceSource* source = nullptr;  ///< must outlive the factors' use
  double robot_radius = 0.5;                         ///< r [m]
  double safety_distance = 0.2;                      ///< eps [m]
  double sigma = 0.1;                                ///< sigma_obs [m]; weight 1 / sigma^2
  double time = 0.0;                                 ///< scene time of the graph's root [s]
  /// false (paper): every factor sees the obstacles at `time`. true: a factor at time offset s
  /// after the root queries `time + s` (with a predicting DistanceSource: the predicted poses).
  bool time_aware = false;
  /// Growth of the margin with look-ahead [m/s]: a hinge point s seconds after the root wants
  /// eps + min(growth * s, growth_cap) of clearance. 0: a constant margin (the paper).
  double growth = 0.0;
  double growth_cap = 0.0;  ///< largest extra margin [m]

  /// The cut-off r + eps at the root.
  double cutoff() const { return robot_radius + safety_distance; }
  /// The cut-off of a hinge point `offset` seconds after the root [m].
  double cutoffAt(double offset) const {
    return growth > 0.0 ? cutoff() + std::min(growth * std::max(offset, 0.0), growth_cap)
                        : cutoff();
  }
  /// The largest cut-off of any hinge point [m].
  double maxCutoff() const { return growth > 0.0 ? cutoff() + growth_cap : cutoff(); }
  double queryTime(double offset) const { return time_aware ? time + offset : time; }
};

namespace detail {
/// Per-thread buffer for distance queries, so evaluate() does not allocate in steady state.
inline std::vector<distance::ObstacleDistance>& distanceScratch() {
  thread_local std::vector<distance::ObstacleDistance> scratch;
  return scratch;
}

/// Keeps the `max_rows` deepest hits when a source reports more (never the case when max_rows
/// is the obstacle count).
inline int clampHits(std::vector<distance::ObstacleDistance>& hits, int max_rows) {
  if (static_cast<int>(hits.size()) > max_rows) {
    std::nth_element(hits.begin(), hits.begin() + max_rows, hits.end(),
                     [](const auto& a, const auto& b) { return a.distance < b.distance; });
    hits.resize(max_rows);
  }
  return static_cast<int>(hits.size());
}
}  // namespace detail

namespace detail {
/// Writes the hinge rows for position p, `offset` seconds after the graph's root. Jacobian rows
/// w.r.t. a state are -grad^T / sigma on the position block; `lambda` (if given) maps that
/// through the interpolation gain.
template <int D>
int writeHinge(const ObstacleQuery& q, const Eigen::Vector3d& p, double offset, int max_rows,
               int block_dim, double* error, double* j_i, double* j_j,
               const gp::StateMatrix<D>* gain_i, const gp::StateMatrix<D>* gain_j) {
  auto& hits = distanceScratch();
  const double cutoff = q.cutoffAt(offset);
  q.source->distances(p, cutoff, q.queryTime(offset), hits);
  const int rows = clampHits(hits, max_rows);
  const double inv_sigma = 1.0 / q.sigma;
  for (int r = 0; r < rows; ++r) {
    const auto& h = hits[r];
    error[r] = (cutoff - h.distance) * inv_sigma;
    const Eigen::Matrix<double, 1, D> de_dp = -inv_sigma * h.gradient.head<D>().transpose();
    if (j_i) {
      Eigen::Map<Eigen::Matrix<double, 1, 2 * D>> row(j_i + r * block_dim);
      if (gain_i)
        row = de_dp * gain_i->template topRows<D>();
      else
        row << de_dp, Eigen::Matrix<double, 1, D>::Zero();
    }
    if (j_j) {
      Eigen::Map<Eigen::Matrix<double, 1, 2 * D>> row(j_j + r * block_dim);
      row = de_dp * gain_j->template topRows<D>();
    }
  }
  return rows;
}
}  // namespace detail

/// Cost of one obstacle factor and what the same distance query says about collisions.
struct HingeCost {
  double cost = 0.0;  ///< 0.5 ||e||^2, bit-identical to summing evaluate()'s rows
  /// Smallest signed distance among the obstacles within the cut-off [m]; +inf if none. The
  /// point is in collision (docs/design.md §3: d < r) iff this is below the robot radius, because
  /// the cut-off r + eps is never below r.
  double min_distance = 0.0;
  /// A lower bound on the signed distance to every static obstacle (DistanceSource::isStatic),
  /// whose pose no prediction can get wrong: the nearest reported one's, the cut-off when none
  /// is within it, +inf when the source has none.
  double static_distance_bound = 0.0;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< where it was evaluated (z = 0 in 2D)
};

/// What the two obstacle factors share: the query and the factor's time after the graph's root.
class ObstacleFactorBase : public solver::Factor {
 public:
  ObstacleFactorBase(std::vector<solver::Key> keys, std::shared_ptr<const ObstacleQuery> query,
                     double time_offset, int max_obstacles)
      : solver::Factor(std::move(keys), std::max(1, max_obstacles)),
        query_(std::move(query)),
        time_offset_(time_offset) {}

  /// Time of the factor's (first) state after the graph's root [s]; used when time-aware.
  double timeOffset() const { return time_offset_; }
  /// Set by the owner after the root moved (not during evaluation).
  void setTimeOffset(double s) { time_offset_ = s; }
  const ObstacleQuery& query() const { return *query_; }

  /// The hinge point (a support state's position or the GP-interpolated one) for the values x
  /// (as in evaluate()), z = 0 in 2D.
  virtual Eigen::Vector3d point(const double* const* x) const = 0;
  /// Time of the hinge point after the graph's root [s] (the interpolated factor adds tau).
  virtual double pointTimeOffset() const = 0;

  /// Cost and nearest distance from ONE distance query, for best-path extraction: the graph
  /// needs both the edge cost and the collision check at every hinge point, and the query is the
  /// expensive part. Same allocation-free scratch and thread-safety as evaluate().
  HingeCost evaluateCost(const double* const* x) const {
    HingeCost out;
    out.point = point(x);
    auto& hits = detail::distanceScratch();
    const double offset = pointTimeOffset();
    const double cutoff = query_->cutoffAt(offset);
    query_->source->distances(out.point, cutoff, query_->queryTime(offset), hits);
    const int rows = detail::clampHits(hits, maxRows());
    const double inv_sigma = 1.0 / query_->sigma;
    double sum = 0.0;
    out.min_distance = std::numeric_limits<double>::infinity();
    out.static_distance_bound =
        query_->source->hasStaticObstacles() ? cutoff : std::numeric_limits<double>::infinity();
    for (int r = 0; r < rows; ++r) {
      // The same expression as writeHinge, so the cost equals the optimiser's to the bit.
      const double e = (cutoff - hits[r].distance) * inv_sigma;
      sum += e * e;
      out.min_distance = std::min(out.min_distance, hits[r].distance);
      if (query_->source->isStatic(hits[r].obstacle)) {
        out.static_distance_bound = std::min(out.static_distance_bound, hits[r].distance);
      }
    }
    out.cost = 0.5 * sum;
    return out;
  }

 protected:
  std::shared_ptr<const ObstacleQuery> query_;
  double time_offset_;
};

/// Hinge on the position of one support state [p; v] (p in R^D).
template <int D>
class ObstacleFactor final : public ObstacleFactorBase {
 public:
  /// @param time_offset time of this state after the graph's root [s] (used when time-aware).
  /// @param max_obstacles most obstacles one query can report (the scene's obstacle count).
  ObstacleFactor(solver::Key key, std::shared_ptr<const ObstacleQuery> query, double time_offset,
                 int max_obstacles)
      : ObstacleFactorBase({key}, std::move(query), time_offset, max_obstacles) {}

  int evaluate(const double* const* x, int block_dim, double* error,
               double* const* jacobians) const override {
    return detail::writeHinge<D>(*query_, point(x), time_offset_, maxRows(), block_dim, error,
                                 jacobians ? jacobians[0] : nullptr, nullptr, nullptr, nullptr);
  }

  Eigen::Vector3d point(const double* const* x) const override {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    p.head<D>() = solver::ConstVectorMap<D>(x[0]);
    return p;
  }
  double pointTimeOffset() const override { return time_offset_; }
};

/// Hinge at the GP-interpolated point x(tau) = Lambda x_i + Psi x_j between two support states.
template <int D>
class InterpolatedObstacleFactor final : public ObstacleFactorBase {
 public:
  /// @param tau time after x_i [s], 0 < tau < dt; @param dt time from x_i to x_j [s].
  /// @param time_offset time of x_i after the graph's root [s].
  InterpolatedObstacleFactor(solver::Key key_i, solver::Key key_j,
                             std::shared_ptr<const ObstacleQuery> query, double tau, double dt,
                             double time_offset, int max_obstacles)
      : InterpolatedObstacleFactor(key_i, key_j, std::move(query),
                                   std::make_shared<const gp::GpInterpolator<D>>(tau, dt),
                                   time_offset, max_obstacles) {}
  /// The same with a shared, precomputed interpolator: a graph's edges share a few of them.
  /// Building Lambda and Psi for every factor was most of the graph construction time, and a
  /// 272-byte copy of them in every factor (2D) made this evaluate the top of the replan
  /// profile, waiting on those loads as the optimiser streams over the factors.
  InterpolatedObstacleFactor(solver::Key key_i, solver::Key key_j,
                             std::shared_ptr<const ObstacleQuery> query,
                             std::shared_ptr<const gp::GpInterpolator<D>> interpolator,
                             double time_offset, int max_obstacles)
      : ObstacleFactorBase({key_i, key_j}, std::move(query), time_offset, max_obstacles),
        interpolator_(std::move(interpolator)) {
    if (!interpolator_) throw std::invalid_argument("InterpolatedObstacleFactor: no interpolator");
  }

  int evaluate(const double* const* x, int block_dim, double* error,
               double* const* jacobians) const override;
  Eigen::Vector3d point(const double* const* x) const override { return interpolatedPoint(x); }
  double pointTimeOffset() const override { return time_offset_ + interpolator_->tau(); }

  const gp::GpInterpolator<D>& interpolator() const { return *interpolator_; }

 private:
  // Forced inline: evaluate() is the optimiser's hottest call and the compiler's heuristics
  // inlined this in some translation units and not in others (2 % of a GPMP2 solve).
  EIGEN_ALWAYS_INLINE Eigen::Vector3d interpolatedPoint(const double* const* x) const {
    const gp::State<D> xi = solver::ConstVectorMap<2 * D>(x[0]);
    const gp::State<D> xj = solver::ConstVectorMap<2 * D>(x[1]);
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    p.template head<D>() = interpolator_->interpolate(xi, xj).template head<D>();
    return p;
  }

  std::shared_ptr<const gp::GpInterpolator<D>> interpolator_;  // never null
};

// ---- implementation -------------------------------------------------------------------------

template <int D>
int InterpolatedObstacleFactor<D>::evaluate(const double* const* x, int block_dim, double* error,
                                            double* const* jacobians) const {
  return detail::writeHinge<D>(*query_, interpolatedPoint(x), pointTimeOffset(), maxRows(),
                               block_dim, error, jacobians ? jacobians[0] : nullptr,
                               jacobians ? jacobians[1] : nullptr, &interpolator_->lambda(),
                               &interpolator_->psi());
}

// Instantiated once, in src/factors/ObstacleFactors.cpp, so that the optimiser's hottest
// functions are compiled in one known place rather than in whichever user's copy the linker keeps.
extern template class ObstacleFactor<2>;
extern template class ObstacleFactor<3>;
extern template class InterpolatedObstacleFactor<2>;
extern template class InterpolatedObstacleFactor<3>;
extern template int detail::writeHinge<2>(const ObstacleQuery&, const Eigen::Vector3d&, double, int,
                                          int, double*, double*, double*, const gp::StateMatrix<2>*,
                                          const gp::StateMatrix<2>*);
extern template int detail::writeHinge<3>(const ObstacleQuery&, const Eigen::Vector3d&, double, int,
                                          int, double*, double*, double*, const gp::StateMatrix<3>*,
                                          const gp::StateMatrix<3>*);

}  // namespace posh::factors
