#include "posh/ompl_bridge/OmplScene.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "posh/scene/Track.h"

namespace posh::ompl_bridge {

using namespace posh::scene;  // the bridge is the OMPL face of the scene layer

namespace ob = ompl::base;

std::shared_ptr<ob::RealVectorStateSpace> makeStateSpace(const Scene& scene) {
  const int d = scene.dimension();
  auto space = std::make_shared<ob::RealVectorStateSpace>(d);
  ob::RealVectorBounds bounds(d);
  for (int k = 0; k < d; ++k) {
    bounds.setLow(k, scene.workspace.lower[k]);
    bounds.setHigh(k, scene.workspace.upper[k]);
  }
  space->setBounds(bounds);
  return space;
}

ob::SpaceInformationPtr makeSpaceInformation(std::shared_ptr<DynamicScene> scene) {
  auto si = std::make_shared<ob::SpaceInformation>(makeStateSpace(scene->scene()));
  auto checker = std::make_shared<SceneValidityChecker>(si, scene);
  si->setStateValidityChecker(checker);
  si->setMotionValidator(std::make_shared<SceneMotionValidator>(si, checker));
  si->setup();
  return si;
}

Vec3 toPosition(const ob::State* state, int dimension) {
  const auto* s = state->as<ob::RealVectorStateSpace::StateType>();
  Vec3 p = Vec3::Zero();
  for (int k = 0; k < dimension; ++k) p[k] = s->values[k];
  return p;
}

void fromPosition(const Vec3& p, int dimension, ob::State* state) {
  auto* s = state->as<ob::RealVectorStateSpace::StateType>();
  for (int k = 0; k < dimension; ++k) s->values[k] = p[k];
}

double maxObstacleSpeed(const Scene& scene) {
  double v = 0.0;
  for (const auto& o : scene.obstacles) {
    switch (o.motion.kind) {
      case MotionKind::Static:
        break;
      case MotionKind::Bounce:
        v = std::max(v, o.motion.velocity.norm());
        break;
      case MotionKind::RandomAcceleration:
        v = std::max(v, o.motion.max_speed);
        break;
      case MotionKind::Waypoints:
        v = std::max(v, o.motion.speed);
        break;
      case MotionKind::Track:
        v = std::max(v, trackMaxSpeed(o.motion));
        break;
    }
  }
  return v;
}

// ---- SceneValidityChecker -------------------------------------------------------------------

SceneValidityChecker::SceneValidityChecker(const ob::SpaceInformationPtr& si,
                                           std::shared_ptr<const DynamicScene> scene)
    : ob::StateValidityChecker(si),
      scene_(std::move(scene)),
      dimension_(scene_->scene().dimension()),
      distance_(*scene_),
      lipschitz_(scene_->scene().map ? std::sqrt(2.0) : 1.0) {
  specs_.clearanceComputationType = ob::StateValidityCheckerSpecs::EXACT;
}

double SceneValidityChecker::clearanceAt(const Vec3& p, double t) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return distance_.minDistance(p, t) - scene_->scene().robot.radius;
}

bool SceneValidityChecker::isValidAt(const Vec3& p, double t) const {
  return scene_->scene().workspace.contains(p) && clearanceAt(p, t) >= 0.0;
}

bool SceneValidityChecker::isValid(const ob::State* state) const {
  return si_->satisfiesBounds(state) && clearance(state) >= 0.0;
}

bool SceneValidityChecker::isValid(const ob::State* state, double& dist) const {
  dist = clearance(state);
  return si_->satisfiesBounds(state) && dist >= 0.0;
}

double SceneValidityChecker::clearance(const ob::State* state) const {
  return clearanceAt(toPosition(state, dimension_), scene_->time());
}

// ---- SceneMotionValidator -------------------------------------------------------------------

SceneMotionValidator::SceneMotionValidator(const ob::SpaceInformationPtr& si,
                                           std::shared_ptr<const SceneValidityChecker> checker,
                                           double tolerance)
    : ob::MotionValidator(si),
      checker_(std::move(checker)),
      tolerance_(tolerance),
      robot_speed_(checker_->dynamicScene().scene().robot.max_speed),
      obstacle_speed_(maxObstacleSpeed(checker_->dynamicScene().scene())),
      lipschitz_(checker_->clearanceLipschitz()),
      closing_speed_(lipschitz_ * robot_speed_ + obstacle_speed_) {}

double SceneMotionValidator::validFraction(const Vec3& a, const Vec3& b, double t0) const {
  return fraction(a, b, t0, (b - a).norm() / robot_speed_, closing_speed_);
}

SceneMotionValidator::Timing SceneMotionValidator::timing(const Vec3& a, const Vec3& b, double ta,
                                                          double tb) const {
  const double duration = std::max(0.0, tb - ta);
  const double length = (b - a).norm();
  // The robot moves at the segment's own speed; a zero-duration jump at its top speed.
  const double speed = duration > 0.0 ? length / duration : robot_speed_;
  return {ta, duration > 0.0 ? duration : length / robot_speed_,
          lipschitz_ * speed + obstacle_speed_};
}

double SceneMotionValidator::validFractionAt(const Vec3& a, double ta, const Vec3& b,
                                             double tb) const {
  const Timing m = timing(a, b, ta, tb);
  return fraction(a, b, m.start, m.duration, m.closing);
}

double SceneMotionValidator::fraction(const Vec3& a, const Vec3& b, double t0, double duration,
                                      double closing) const {
  const Workspace& ws = checker_->dynamicScene().scene().workspace;
  // The workspace is a box, so a segment between two points inside it stays inside.
  if (!ws.contains(a)) return 0.0;
  double tau = 0.0;  // time since t0 [s]
  double last_valid = 0.0;
  for (;;) {
    const double s = duration > 0.0 ? tau / duration : 1.0;
    const double c = checker_->clearanceAt(a + s * (b - a), t0 + tau);
    if (!(c >= 0.0)) return last_valid;
    last_valid = s;
    if (tau >= duration) break;
    tau = std::min(duration, tau + std::max(c, tolerance_) / closing);
  }
  return ws.contains(b) ? 1.0 : last_valid;
}

std::size_t SceneMotionValidator::validSegments(const std::vector<Vec3>& points, double t0,
                                                const std::function<bool()>& stop) const {
  // Each segment's motion starts again at t0, at the robot's top speed (as checkMotion).
  return certifiedSegments(
      points,
      [&](std::size_t i) {
        return Timing{t0, (points[i + 1] - points[i]).norm() / robot_speed_, closing_speed_};
      },
      stop);
}

std::size_t SceneMotionValidator::validSegmentsAt(const std::vector<Vec3>& points,
                                                  const std::vector<double>& times,
                                                  const std::function<bool()>& stop) const {
  if (times.size() != points.size()) {
    throw std::invalid_argument("validSegmentsAt: one time per point");
  }
  return certifiedSegments(
      points,
      [&](std::size_t i) { return timing(points[i], points[i + 1], times[i], times[i + 1]); },
      stop);
}

std::size_t SceneMotionValidator::certifiedSegments(
    const std::vector<Vec3>& points, const std::function<Timing(std::size_t)>& segment_timing,
    const std::function<bool()>& stop) const {
  if (points.size() < 2) return 0;
  const Workspace& ws = checker_->dynamicScene().scene().workspace;
  // The last query: clearance c at (p, t) bounds the clearance at (x, u) from below by
  // c - L |x - p| - v_obstacle |u - t|.
  Vec3 cert_p = Vec3::Zero();
  double cert_t = 0.0;
  double cert_c = -std::numeric_limits<double>::infinity();
  const double margin = 0.5 * tolerance_;  // clearance every certified point keeps [m]
  for (std::size_t i = 0; i + 1 < points.size(); ++i) {
    if (stop && stop()) return i;
    const Vec3& a = points[i];
    const Vec3& b = points[i + 1];
    // The workspace is a box: a segment between two points inside it stays inside.
    if (!ws.contains(a) || !ws.contains(b)) return i;
    const Timing m = segment_timing(i);
    double tau = 0.0;  // time since the segment's start [s]
    bool certified = true;
    for (;;) {
      const double s = m.duration > 0.0 ? tau / m.duration : 1.0;
      const Vec3 x = a + s * (b - a);
      const double t = m.start + tau;
      double c = cert_c - lipschitz_ * (x - cert_p).norm() - obstacle_speed_ * std::abs(t - cert_t);
      if (!(c >= tolerance_)) {
        c = checker_->clearanceAt(x, t);
        if (!(c >= tolerance_)) {
          certified = false;
          break;
        }
        cert_p = x;
        cert_t = t;
        cert_c = c;
      }
      if (tau >= m.duration) break;
      // Until then the clearance stays above the margin.
      tau = std::min(m.duration, tau + (c - margin) / m.closing);
    }
    if (!certified) {
      // Near contact: the validator's own samples decide.
      cert_c = -std::numeric_limits<double>::infinity();
      if (fraction(a, b, m.start, m.duration, m.closing) < 1.0) return i;
    }
    ++valid_;
  }
  return points.size() - 1;
}

bool SceneMotionValidator::checkMotion(const ob::State* s1, const ob::State* s2) const {
  const int d = checker_->dynamicScene().scene().dimension();
  const bool ok =
      validFraction(toPosition(s1, d), toPosition(s2, d), checker_->dynamicScene().time()) >= 1.0;
  if (ok)
    ++valid_;
  else
    ++invalid_;
  return ok;
}

bool SceneMotionValidator::checkMotion(const ob::State* s1, const ob::State* s2,
                                       std::pair<ob::State*, double>& lastValid) const {
  const int d = checker_->dynamicScene().scene().dimension();
  const double f =
      validFraction(toPosition(s1, d), toPosition(s2, d), checker_->dynamicScene().time());
  if (f >= 1.0) {
    ++valid_;
    return true;
  }
  if (lastValid.first != nullptr) si_->getStateSpace()->interpolate(s1, s2, f, lastValid.first);
  lastValid.second = f;
  ++invalid_;
  return false;
}

}  // namespace posh::ompl_bridge
