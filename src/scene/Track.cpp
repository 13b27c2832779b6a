#include "posh/scene/Track.h"

#include <algorithm>
#include <cmath>

namespace posh::scene {

namespace {

// Index k of the last sample with times[k] <= t (0 if t is before the first).
std::size_t lastAtOrBefore(const std::vector<double>& times, double t) {
  const auto it = std::upper_bound(times.begin(), times.end(), t);
  return it == times.begin() ? 0 : static_cast<std::size_t>(it - times.begin()) - 1;
}

}  // namespace

std::string trackProblem(const MotionSpec& m, std::string* field) {
  auto set = [field](const std::string& f) {
    if (field) *field = f;
  };
  if (m.times.size() < 2) {
    set(".times");
    return "a track needs at least 2 samples, got " + std::to_string(m.times.size());
  }
  if (m.points.size() != m.times.size()) {
    set(".points");
    return "has " + std::to_string(m.points.size()) + " points for " +
           std::to_string(m.times.size()) + " times";
  }
  for (std::size_t k = 0; k < m.times.size(); ++k) {
    if (!std::isfinite(m.times[k])) {
      set(".times[" + std::to_string(k) + "]");
      return "must be finite";
    }
    if (k > 0 && !(m.times[k] > m.times[k - 1])) {
      set(".times[" + std::to_string(k) + "]");
      return "times must increase strictly: " + std::to_string(m.times[k]) + " after " +
             std::to_string(m.times[k - 1]);
    }
    if (!m.points[k].allFinite()) {
      set(".points[" + std::to_string(k) + "]");
      return "must be finite";
    }
  }
  if (std::isnan(m.present_from) || std::isnan(m.present_until) ||
      !(m.present_from <= m.present_until)) {
    set(".present");
    return "needs present[0] <= present[1]";
  }
  return "";
}

Vec3 trackPosition(const MotionSpec& m, double t, Vec3* velocity) {
  if (velocity) velocity->setZero();
  if (m.times.empty()) return Vec3::Zero();
  if (!(t > m.times.front())) return m.points.front();
  if (!(t < m.times.back())) return m.points.back();
  const std::size_t k = lastAtOrBefore(m.times, t);
  const double span = m.times[k + 1] - m.times[k];
  const Vec3 v = (m.points[k + 1] - m.points[k]) / span;
  if (velocity) *velocity = v;
  return m.points[k] + v * (t - m.times[k]);
}

Vec3 trackObservedVelocity(const MotionSpec& m, double t_now) {
  if (m.times.size() < 2 || !(t_now >= m.times[1])) return Vec3::Zero();
  const std::size_t k = lastAtOrBefore(m.times, t_now);
  return (m.points[k] - m.points[k - 1]) / (m.times[k] - m.times[k - 1]);
}

Vec3 trackPrediction(const MotionSpec& m, double t_now, double t) {
  if (m.times.empty()) return Vec3::Zero();
  if (!(t_now >= m.times.front())) return m.points.front();
  const std::size_t k = lastAtOrBefore(m.times, t_now);
  return m.points[k] + trackObservedVelocity(m, t_now) * (t - m.times[k]);
}

double trackMaxSpeed(const MotionSpec& m) {
  double v = 0.0;
  for (std::size_t k = 1; k < m.times.size() && k < m.points.size(); ++k) {
    v = std::max(v, (m.points[k] - m.points[k - 1]).norm() / (m.times[k] - m.times[k - 1]));
  }
  return v;
}

}  // namespace posh::scene
