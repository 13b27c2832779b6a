#include "posh/graph/SpaceTimeSeeder.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "posh/homotopy/HSignature.h"

namespace posh::graph {

using Eigen::Vector3d;
using Eigen::VectorXd;

namespace {
// Check times per graph layer: the layer itself and its midpoint, so that a seed does not pass
// an obstacle between two layers (the search inflates by the distance covered in between).
constexpr int kChecksPerLayer = 1;
// Most cells per search layer (2D: 256 x 256): the first solve pays for the search.
constexpr double kMaxSeedCells = 65536.0;
// The seed's last entry is the graph's goal itself, up to a cell from where the search ended,
// so its last step can exceed what the search allowed: steps are shortened backwards to `reach`
// [m] until one already fits (on the tuning windows, 46 of 70 rescue chains were infeasible
// only by the speed of their last edge).
void fitTail(std::vector<VectorXd>& seed, double reach) {
  for (std::size_t k = seed.size() - 1; k-- > 1;) {
    const VectorXd step = seed[k] - seed[k + 1];
    const double length = step.norm();
    if (length <= reach) return;
    seed[k] = seed[k + 1] + (reach / length) * step;
  }
}

}  // namespace

SpaceTimeSeeder::SpaceTimeSeeder(const distance::DistanceSource& source,
                                 const SpaceTimeProblem& world)
    : source_(source), problem_(world) {}

SeedPlan SpaceTimeSeeder::plan(const TrajectoryGraphSettings& settings,
                               const SeedRequest& request) {
  const auto t0 = std::chrono::steady_clock::now();
  SeedPlan out;
  out.layers = std::max(2, request.max_layers);
  out.earliest_arrival = std::numeric_limits<double>::quiet_NaN();
  const int d = static_cast<int>(request.start.size());
  const double speed_of_world = problem_.max_speed;
  const Eigen::Vector3d box_lower = problem_.lower, box_upper = problem_.upper;
  const auto finish = [&]() {
    problem_.max_speed = speed_of_world;
    problem_.lower = box_lower;
    problem_.upper = box_upper;
    out.search_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return out;
  };
  if (!(problem_.max_speed > 0) || !(settings.dt > 0)) return finish();
  SpaceTimeProblem& p = problem_;
  // Seeds no faster than where the speed hinge starts: an edge faster than max_speed is
  // infeasible, and the optimisation moves a seed's layers a little.
  p.max_speed = kSpeedHingeFraction * speed_of_world;
  p.start.setZero();
  p.goal.setZero();
  p.start.head(d) = request.start;
  p.goal.head(d) = request.goal;
  const int layers = out.layers;
  p.times.resize(static_cast<std::size_t>(layers) * kChecksPerLayer + 1);
  for (std::size_t j = 0; j < p.times.size(); ++j) {
    p.times[j] = request.time + settings.dt * static_cast<double>(j) / kChecksPerLayer;
  }
  p.arrival_stride = kChecksPerLayer;
  if (request.clip_box) {
    p.lower = p.lower.cwiseMax(request.lower);
    p.upper = p.upper.cwiseMin(request.upper);
  }
  std::vector<char> moving_flags;
  if (request.frozen) {
    moving_flags.swap(p.static_obstacles);
    p.static_obstacles.assign(static_cast<std::size_t>(std::max(1, settings.max_obstacles)), 1);
  }
  SpaceTimeOptions options;
  options.layer_stride = kChecksPerLayer;  // one search layer per graph layer
  options.path = false;
  // Cells: half a robot radius, and at most a third of a layer's reach so that the grid's
  // directions keep about 90 % of the speed; coarser when there would be more than
  // kMaxSeedCells (the search's cost is about proportional to the cells).
  double area = 1.0;
  for (int a = 0; a < d; ++a) area *= p.upper[a] - p.lower[a];
  double cell = p.max_speed * settings.dt / 3.0;
  if (problem_.robot_radius > 0) cell = std::min(cell, 0.5 * problem_.robot_radius);
  cell = std::max(cell, std::pow(area / kMaxSeedCells, 1.0 / d));
  options.resolution = cell;
  if (request.slack > 0) {
    options.end_after_arrival = request.slack;
    options.end_min_layers = kMinArrivalLayers;
  }
  SpaceTimeSearch search(source_, options);
  // The goal ball holds at least one cell centre: a cell.
  p.goal_tolerance = std::max(cell, request.goal_tolerance);
  SpaceTimeResult r;
  try {
    // First with the clearance the obstacle cost asks for, so that seeds and the arrival leave
    // the optimisation room (against the robot radius alone, seeds hugging obstacles cost the
    // forest family 15 points of success on seeds 100-139); then, if that finds nothing and the
    // request allows it, with the radius alone.
    const double radius = p.robot_radius;
    p.robot_radius = radius + settings.safety_distance;
    r = search.solve(p);
    p.robot_radius = radius;
    if (!r.feasible && !request.margin_only) r = search.solve(p);
  } catch (const std::invalid_argument&) {
    // Too large a box or too many layers for the search: plan as before it existed.
    if (request.frozen) p.static_obstacles.swap(moving_flags);
    return finish();
  }
  if (request.frozen) p.static_obstacles.swap(moving_flags);
  if (!r.feasible) return finish();
  out.feasible = true;
  out.earliest_arrival = r.arrival_time - request.time;
  out.layers = static_cast<int>(r.layer_times.size()) - 1;
  if (out.layers < 2) return finish();  // the search cannot end before 2 layers, but be safe
  // The end: a trajectory guided straight at the goal ends in the ball's cell nearest it.
  std::vector<Vector3d> guide(static_cast<std::size_t>(out.layers) + 1, Vector3d::Zero());
  for (std::size_t k = 0; k < guide.size(); ++k) {
    const double s = static_cast<double>(k) / out.layers;
    guide[k].head(d) = request.start + s * (request.goal - request.start);
  }
  out.end =
      request.goal_tolerance > 0 ? VectorXd(search.guidedPath(guide).back().head(d)) : request.goal;
  if (!request.seeds) return finish();
  // A walk of the search as a seed: from the start itself to the graph's end, its tail fitted
  // to the speed limit.
  const auto toSeed = [&](const std::vector<Vector3d>& path, std::vector<VectorXd>& seed) {
    seed.reserve(path.size());
    for (const auto& q : path) seed.push_back(q.head(d));
    seed.front() = request.start;
    seed.back() = out.end;
    fitTail(seed, p.max_speed * settings.dt);
  };
  if (request.guides != nullptr) {
    out.seeds.assign(request.guides->size(), {});
    for (std::size_t g = 0; g < request.guides->size(); ++g) {
      const std::vector<VectorXd>& given = (*request.guides)[g];
      if (given.size() != guide.size()) {
        throw std::invalid_argument("SpaceTimeSeeder::plan: a guide has " +
                                    std::to_string(given.size()) + " positions, not " +
                                    std::to_string(guide.size()));
      }
      for (std::size_t k = 0; k < guide.size(); ++k) guide[k].head(d) = given[k];
      toSeed(search.guidedPath(guide), out.seeds[g]);
    }
    return finish();
  }
  // One seed per chain near its ellipse; a seed in the class of an earlier one keeps the
  // ellipse, so the chains still explore distinct classes (2D).
  const int chains = settings.chains;
  const double total = out.layers * settings.dt;
  const bool classes = d == 2 && source_.obstacleDiscs(request.time, discs_);
  std::vector<Eigen::Vector2d> centres;
  if (classes) {
    for (const auto& disc : discs_) centres.push_back(disc.centre.head<2>());
  }
  std::vector<homotopy::Word> words;
  std::vector<Eigen::Vector2d> planar;
  out.seeds.assign(static_cast<std::size_t>(chains), {});
  // Outer chains first: their guides are the most distinct, so a middle chain whose guide
  // crosses an obstacle is the one that repeats a class (and keeps its ellipse).
  std::vector<int> order(static_cast<std::size_t>(chains));
  for (int c = 0; c < chains; ++c) order[static_cast<std::size_t>(c)] = c;
  const double middle = 0.5 * (chains - 1);
  std::stable_sort(order.begin(), order.end(), [middle](int a, int b) {
    return std::fabs(a - middle) > std::fabs(b - middle);
  });
  for (const int c : order) {
    const InitialShape shape(request.start, request.goal, c, chains, settings.ellipse_ratio, total);
    const std::vector<VectorXd> ellipse = shape.positions(out.layers);
    for (std::size_t k = 0; k < ellipse.size(); ++k) guide[k].head(d) = ellipse[k];
    const std::vector<Vector3d> path = search.guidedPath(guide);
    if (classes) {
      planar.clear();
      for (const auto& q : path) planar.push_back(q.head<2>());
      planar.back() = request.goal.head<2>();
      const homotopy::Word word = homotopy::signature(planar, centres);
      if (std::find(words.begin(), words.end(), word) != words.end()) continue;
      words.push_back(word);
    }
    toSeed(path, out.seeds[static_cast<std::size_t>(c)]);
  }
  return finish();
}

}  // namespace posh::graph
