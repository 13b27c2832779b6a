#include "posh/solver/VelocityProgram.h"

#include <algorithm>
#include <cmath>

namespace posh::solver {

using Eigen::Vector2d;

namespace {

constexpr double kTolerance = 1e-9;  // [m/s]
// Bisection steps on the relaxation: halves a bound of at most a few m/s to below 1e-12.
constexpr int kRelaxationSteps = 50;

double violation(const HalfPlane& h, const Vector2d& v) {
  return (h.point - v).dot(h.normal);
}

// The velocity nearest `preferred` in the speed disc and in planes[0, count), each moved by
// its slack towards its outside (planes[i] admits (v - point) . normal >= -slack), or false when
// they admit none. Incremental (Seidel): when the optimum of the first i planes violates plane i,
// the optimum of the first i + 1 lies on plane i's line, a problem in one variable.
bool nearestWithin(const std::vector<HalfPlane>& planes, std::size_t count, std::size_t hard,
                   double hard_slack, double soft_slack, const Vector2d& preferred,
                   double max_speed, Vector2d& out) {
  const auto slack = [&](std::size_t i) { return i < hard ? hard_slack : soft_slack; };
  Vector2d v = preferred;
  const double speed = v.norm();
  if (speed > max_speed) v *= max_speed / speed;
  for (std::size_t i = 0; i < count; ++i) {
    if (violation(planes[i], v) <= slack(i) + kTolerance) continue;
    const Vector2d& n = planes[i].normal;
    const Vector2d q = planes[i].point - slack(i) * n;  // on the moved line
    const Vector2d d(-n.y(), n.x());                    // along it
    // The line's part in the disc: |q + t d|^2 <= max_speed^2.
    const double qd = q.dot(d);
    const double discriminant = qd * qd - (q.squaredNorm() - max_speed * max_speed);
    if (discriminant < 0.0) return false;
    const double root = std::sqrt(discriminant);
    double lo = -qd - root, hi = -qd + root;
    for (std::size_t j = 0; j < i; ++j) {
      const Vector2d& nj = planes[j].normal;
      const Vector2d qj = planes[j].point - slack(j) * nj;
      // (q + t d - qj) . nj >= 0, i.e. t (d . nj) >= (qj - q) . nj.
      const double a = d.dot(nj), b = (qj - q).dot(nj);
      if (std::fabs(a) < kTolerance) {
        if (b > kTolerance) return false;  // parallel, and plane i's line is outside plane j
        continue;
      }
      if (a > 0.0)
        lo = std::max(lo, b / a);
      else
        hi = std::min(hi, b / a);
    }
    if (lo > hi) {
      if (lo - hi > kTolerance) return false;
      lo = hi = 0.5 * (lo + hi);
    }
    v = q + std::clamp((preferred - q).dot(d), lo, hi) * d;
  }
  out = v;
  return true;
}

}  // namespace

VelocityChoice nearestVelocity(const std::vector<HalfPlane>& planes, std::size_t hard,
                               const Vector2d& preferred, double max_speed) {
  VelocityChoice c;
  max_speed = std::max(0.0, max_speed);
  hard = std::min(hard, planes.size());
  if (nearestWithin(planes, planes.size(), hard, 0.0, 0.0, preferred, max_speed, c.velocity)) {
    c.feasible = true;
    return c;
  }
  // Relax the soft planes, or every plane when the hard ones alone admit nothing, by the least
  // common slack that admits a velocity: at `hi` the velocity `base` satisfies them all.
  Vector2d base = Vector2d::Zero();
  const bool keep_hard = nearestWithin(planes, hard, hard, 0.0, 0.0, preferred, max_speed, base);
  if (!keep_hard) base.setZero();
  double lo = 0.0, hi = 0.0;
  for (std::size_t i = keep_hard ? hard : 0; i < planes.size(); ++i) {
    hi = std::max(hi, violation(planes[i], base));
  }
  const double hard_of = keep_hard ? 0.0 : 1.0;  // the hard planes' share of the slack
  Vector2d v = base;
  if (!nearestWithin(planes, planes.size(), hard, hard_of * hi, hi, preferred, max_speed, v)) {
    v = base;  // rounding at the bound: base satisfies it by construction
  }
  for (int k = 0; k < kRelaxationSteps && hi - lo > kTolerance * (1.0 + hi); ++k) {
    const double mid = 0.5 * (lo + hi);
    Vector2d at_mid;
    if (nearestWithin(planes, planes.size(), hard, hard_of * mid, mid, preferred, max_speed,
                      at_mid)) {
      hi = mid;
      v = at_mid;
    } else {
      lo = mid;
    }
  }
  c.velocity = v;
  c.violation = hi;
  return c;
}

HalfPlane orcaHalfPlane(const Vector2d& relative_position, const Vector2d& own_velocity,
                        const Vector2d& neighbour_velocity, double combined_radius, double horizon,
                        double step, double responsibility) {
  const Vector2d& p = relative_position;
  const Vector2d relative_velocity = own_velocity - neighbour_velocity;
  const double r = combined_radius;
  const double distance2 = p.squaredNorm(), r2 = r * r;
  Vector2d u, n;  // to the nearest boundary point of the velocity obstacle; its outward normal
  if (distance2 > r2) {
    // The velocity obstacle: the cone from the origin tangent to the disc (p, r), cut off in
    // front by the disc (p / horizon, r / horizon).
    const Vector2d w = relative_velocity - p / horizon;
    const double w2 = w.squaredNorm(), wp = w.dot(p);
    if (wp < 0.0 && wp * wp > r2 * w2) {
      // Nearest the cut-off disc's front arc.
      const double length = std::sqrt(w2);
      n = w / length;
      u = (r / horizon - length) * n;
    } else {
      // Nearest one of the cone's legs (tangent directions from the origin).
      const double leg = std::sqrt(distance2 - r2);
      Vector2d direction;
      if (p.x() * w.y() - p.y() * w.x() > 0.0) {
        direction = Vector2d(p.x() * leg - p.y() * r, p.x() * r + p.y() * leg) / distance2;
        n = Vector2d(-direction.y(), direction.x());
      } else {
        direction = Vector2d(p.x() * leg + p.y() * r, -p.x() * r + p.y() * leg) / distance2;
        n = Vector2d(direction.y(), -direction.x());
      }
      u = relative_velocity.dot(direction) * direction - relative_velocity;
    }
  } else {
    // Overlapping now: the velocities that separate the discs within one step.
    const Vector2d w = relative_velocity - p / step;
    const double length = w.norm();
    const double to_neighbour = std::sqrt(distance2);
    n = length > 0.0         ? Vector2d(w / length)
        : to_neighbour > 0.0 ? Vector2d(-p / to_neighbour)
                             : Vector2d::UnitX();
    u = (r / step - length) * n;
  }
  HalfPlane h;
  h.point = own_velocity + responsibility * u;
  h.normal = n;
  return h;
}

}  // namespace posh::solver
