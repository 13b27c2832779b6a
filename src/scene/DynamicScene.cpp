#include "posh/scene/DynamicScene.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "posh/scene/Track.h"
#include "posh/util/Random.h"

namespace posh::scene {

namespace {

// Position of a point moving at constant speed v inside [lo, hi] and reflecting off both ends,
// after time tau, starting from x (assumed inside). `flip` is +1 while the current velocity equals
// v and -1 after an odd number of reflections. The path is the triangle wave obtained by folding
// the unfolded coordinate (x - lo) + v * tau into [0, 2L], L = hi - lo.
struct Fold {
  double x;
  double flip;
};

Fold foldMove(double x, double v, double tau, double lo, double hi) {
  const double direct = x + v * tau;
  // No reflection yet: the straight line, so that t = 0 gives x bit for bit.
  if (direct >= lo && direct <= hi) return {direct, 1.0};
  const double length = hi - lo;
  if (!(length > 0.0)) return {lo, 0.0};  // degenerate range: the component cannot move
  const double period = 2.0 * length;
  double u = std::fmod((x - lo) + v * tau, period);
  if (u < 0.0) u += period;
  if (u >= period) u = 0.0;  // fmod + period can round up to period
  if (u <= length) return {lo + u, 1.0};
  return {hi - (u - length), -1.0};
}

void checkTime(double t) {
  if (!std::isfinite(t) || t < 0.0) {
    throw std::invalid_argument("DynamicScene: time must be finite and >= 0, got " +
                                std::to_string(t));
  }
}

// Upper bound on lazily generated random-acceleration steps per obstacle (48 bytes each), so a
// query at an absurd time fails cleanly instead of exhausting memory.
constexpr std::size_t kMaxRandomSteps = std::size_t{1} << 22;

// Uniform sample in the unit disc (dimension 2) or ball (3) by rejection from the enclosing
// square/cube: uses only exact IEEE arithmetic on the generator's output, so it reproduces bit
// for bit on every platform.
Vec3 unitBallSample(util::Rng& rng, int dimension) {
  for (;;) {
    Vec3 u = Vec3::Zero();
    for (int d = 0; d < dimension; ++d) u[d] = 2.0 * rng.uniform() - 1.0;
    if (u.squaredNorm() <= 1.0) return u;
  }
}

struct Kinematics {
  Vec3 p;
  Vec3 v;
};

}  // namespace

struct DynamicScene::Impl {
  // Closed loop start -> points... -> start, with zero-length legs removed.
  struct Loop {
    std::vector<Vec3> from;     // leg start points
    std::vector<Vec3> dir;      // unit leg directions
    std::vector<double> start;  // arc length at each leg start [m]
    double perimeter = 0.0;     // [m]
  };

  // State at the beginning of a random-acceleration step: the position is inside the workspace
  // and the velocity is the one held during the whole step (after that step's acceleration).
  struct Step {
    Vec3 p;
    Vec3 v;
  };

  struct RandomTrack {
    explicit RandomTrack(std::uint64_t seed) : rng(seed) {}
    std::vector<Step> precomputed;  // immutable after construction: read without locking
    std::mutex mutex;               // guards `extension` and `rng`
    std::vector<Step> extension;    // steps after `precomputed`, generated on demand
    util::Rng rng;                  // positioned after the last generated step
  };

  Impl(const Scene& s, std::uint64_t run_index);
  Kinematics evaluate(std::size_t i, double t) const;
  Step nextStep(std::size_t i, const Step& last, util::Rng& rng) const;
  Step randomStep(std::size_t i, std::size_t step) const;

  const Scene& scene;
  int dim = 2;
  double dt = 0.0;                                   // random-acceleration step period [s]
  std::vector<Loop> loops;                           // per obstacle, used by waypoints
  std::vector<std::unique_ptr<RandomTrack>> tracks;  // per obstacle, used by random motion
};

DynamicScene::Impl::Impl(const Scene& s, std::uint64_t run_index)
    : scene(s), dim(std::clamp(s.dimension(), 1, 3)), dt(s.horizon.dt) {
  const std::size_t n = s.obstacles.size();
  loops.resize(n);
  tracks.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Obstacle& o = s.obstacles[i];
    if (o.motion.kind == MotionKind::Track) {
      const std::string problem = trackProblem(o.motion);
      if (!problem.empty()) {
        throw std::invalid_argument("DynamicScene: obstacle '" + o.name + "': track " + problem);
      }
    }
    if (o.motion.kind == MotionKind::Waypoints) {
      Loop& loop = loops[i];
      std::vector<Vec3> pts;
      pts.push_back(o.center);
      pts.insert(pts.end(), o.motion.points.begin(), o.motion.points.end());
      for (std::size_t k = 0; k < pts.size(); ++k) {
        const Vec3& a = pts[k];
        const Vec3& b = pts[(k + 1) % pts.size()];
        const double len = (b - a).norm();
        if (!(len > 0.0)) continue;
        loop.from.push_back(a);
        loop.dir.push_back((b - a) / len);
        loop.start.push_back(loop.perimeter);
        loop.perimeter += len;
      }
    } else if (o.motion.kind == MotionKind::RandomAcceleration) {
      if (!std::isfinite(dt) || !(dt > 0.0) || !std::isfinite(s.horizon.duration)) {
        throw std::invalid_argument("DynamicScene: random_acceleration needs a finite dt > 0");
      }
      auto track = std::make_unique<RandomTrack>(
          util::mixSeed(s.seed, run_index, static_cast<std::uint64_t>(i)));
      // Twice the horizon covers a full run plus look-ahead without ever taking the lock.
      const double span = std::max(0.0, 2.0 * s.horizon.duration / dt);
      const std::size_t count =
          std::min(kMaxRandomSteps, static_cast<std::size_t>(std::ceil(span)) + 2);
      track->precomputed.reserve(count);
      Vec3 v0 = Vec3::Zero();
      for (int d = 0; d < dim; ++d) v0[d] = o.motion.initial_velocity[d];
      track->precomputed.push_back({o.center, v0});
      while (track->precomputed.size() < count) {
        track->precomputed.push_back(nextStep(i, track->precomputed.back(), track->rng));
      }
      tracks[i] = std::move(track);
    }
  }
}

DynamicScene::Impl::Step DynamicScene::Impl::nextStep(std::size_t i, const Step& last,
                                                      util::Rng& rng) const {
  const Obstacle& o = scene.obstacles[i];
  Step next{Vec3::Zero(), Vec3::Zero()};
  for (int d = 0; d < dim; ++d) {
    const Fold f =
        foldMove(last.p[d], last.v[d], dt, scene.workspace.lower[d], scene.workspace.upper[d]);
    next.p[d] = f.x;
    next.v[d] = f.flip * last.v[d];
  }
  next.v += (o.motion.max_acceleration * dt) * unitBallSample(rng, dim);
  const double speed = next.v.norm();
  if (speed > o.motion.max_speed) next.v *= o.motion.max_speed / speed;
  return next;
}

DynamicScene::Impl::Step DynamicScene::Impl::randomStep(std::size_t i, std::size_t step) const {
  RandomTrack& track = *tracks[i];
  if (step < track.precomputed.size()) return track.precomputed[step];
  if (step >= kMaxRandomSteps) {
    throw std::out_of_range("DynamicScene: time beyond the supported random-acceleration span (" +
                            std::to_string(kMaxRandomSteps) + " steps)");
  }
  std::lock_guard<std::mutex> lock(track.mutex);
  const std::size_t base = track.precomputed.size();
  while (base + track.extension.size() <= step) {
    const Step& last = track.extension.empty() ? track.precomputed.back() : track.extension.back();
    track.extension.push_back(nextStep(i, last, track.rng));
  }
  return track.extension[step - base];
}

Kinematics DynamicScene::Impl::evaluate(std::size_t i, double t) const {
  checkTime(t);
  if (i >= scene.obstacles.size()) {
    throw std::out_of_range("DynamicScene: obstacle index " + std::to_string(i) +
                            " out of range (" + std::to_string(scene.obstacles.size()) + ")");
  }
  const Obstacle& o = scene.obstacles[i];
  Kinematics k{o.center, Vec3::Zero()};
  switch (o.motion.kind) {
    case MotionKind::Static:
      break;
    case MotionKind::Bounce:
      for (int d = 0; d < dim; ++d) {
        const double v = o.motion.velocity[d];
        if (v == 0.0) continue;
        const Fold f = foldMove(o.center[d], v, t, o.motion.lower[d], o.motion.upper[d]);
        k.p[d] = f.x;
        k.v[d] = f.flip * v;
      }
      break;
    case MotionKind::Waypoints: {
      const Loop& loop = loops[i];
      if (!(loop.perimeter > 0.0) || !(o.motion.speed > 0.0)) break;
      const double arc = std::fmod(o.motion.speed * t, loop.perimeter);
      // Last leg whose start is <= arc (the first leg starts at 0 <= arc).
      const auto it = std::upper_bound(loop.start.begin(), loop.start.end(), arc);
      const std::size_t leg = static_cast<std::size_t>(it - loop.start.begin()) - 1;
      k.p = loop.from[leg] + loop.dir[leg] * (arc - loop.start[leg]);
      k.v = loop.dir[leg] * o.motion.speed;
      break;
    }
    case MotionKind::Track:
      k.p = trackPosition(o.motion, t, &k.v);
      break;
    case MotionKind::RandomAcceleration: {
      std::size_t step = static_cast<std::size_t>(std::floor(t / dt));
      double tau = t - static_cast<double>(step) * dt;
      if (tau < 0.0 && step > 0) {  // t / dt rounded up across a step boundary
        --step;
        tau = t - static_cast<double>(step) * dt;
      }
      const Step state = randomStep(i, step);
      for (int d = 0; d < dim; ++d) {
        const Fold f = foldMove(state.p[d], state.v[d], tau, scene.workspace.lower[d],
                                scene.workspace.upper[d]);
        k.p[d] = f.x;
        k.v[d] = f.flip * state.v[d];
      }
      break;
    }
  }
  return k;
}

DynamicScene::DynamicScene(std::shared_ptr<const Scene> scene, std::uint64_t run_index)
    : scene_(std::move(scene)), run_index_(run_index) {
  if (!scene_) throw std::invalid_argument("DynamicScene: null scene");
  // Impl keeps a reference to *scene_, which this object keeps alive (scene_ is never reset).
  impl_ = std::make_shared<Impl>(*scene_, run_index_);
}

void DynamicScene::advance(double dt) {
  if (!std::isfinite(dt) || !(dt > 0.0)) {
    throw std::invalid_argument("DynamicScene::advance: dt must be finite and > 0, got " +
                                std::to_string(dt));
  }
  time_ += dt;
}

Vec3 DynamicScene::position(std::size_t i, double t) const {
  return impl_->evaluate(i, t).p;
}

Vec3 DynamicScene::velocity(std::size_t i, double t) const {
  return impl_->evaluate(i, t).v;
}

ObstaclePose DynamicScene::pose(std::size_t i, double t) const {
  ObstaclePose pose;
  pose.translation = position(i, t);
  pose.rotation = scene_->obstacles[i].rotation;
  return pose;
}

Vec3 DynamicScene::predictedPosition(std::size_t i, double t) const {
  if (!std::isfinite(t)) throw std::invalid_argument("DynamicScene: time must be finite");
  const MotionSpec& motion = scene_->obstacles.at(i).motion;
  // A recorded track predicts from the samples it has shown by now, not from the future ones.
  if (motion.kind == MotionKind::Track) return trackPrediction(motion, time_, t);
  const Kinematics now = impl_->evaluate(i, time_);
  return now.p + now.v * (t - time_);
}

bool DynamicScene::present(std::size_t i, double t) const {
  return scene_->obstacles.at(i).motion.presentAt(t);
}

bool DynamicScene::predictedPresent(std::size_t i, double /*t*/) const {
  // A predictor knows whether the obstacle is there now, not when it will leave or arrive.
  return scene_->obstacles.at(i).motion.presentAt(time_);
}

ObstaclePose DynamicScene::predictedPose(std::size_t i, double t) const {
  ObstaclePose pose;
  pose.translation = predictedPosition(i, t);
  pose.rotation = scene_->obstacles[i].rotation;
  return pose;
}

}  // namespace posh::scene
