#include "posh/graph/CostToGo.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <stdexcept>
#include <string>
#include <utility>

namespace posh::graph {

namespace {
constexpr float kInf = std::numeric_limits<float>::infinity();
}

bool clearOfStaticObstacles(const distance::DistanceSource& source, const Eigen::Vector3d& p,
                            double radius, double t, const std::vector<char>& static_obstacles,
                            std::vector<distance::ObstacleDistance>& scratch) {
  source.distances(p, radius, t, scratch);
  for (const auto& o : scratch) {
    const bool is_static = static_obstacles.empty() || (o.obstacle < static_obstacles.size() &&
                                                        static_obstacles[o.obstacle] != 0);
    if (is_static && o.distance < radius) return false;
  }
  return true;
}

CostToGo::CostToGo(const distance::DistanceSource& source, const CostToGoProblem& p)
    : dim_(p.dimension), goal_(p.goal) {
  if (dim_ != 2 && dim_ != 3) throw std::invalid_argument("CostToGo: dimension must be 2 or 3");
  double volume = 1.0;
  for (int a = 0; a < dim_; ++a) {
    const double extent = p.upper[a] - p.lower[a];
    if (!(extent > 0) || !std::isfinite(extent)) {
      throw std::invalid_argument("CostToGo: the box must be finite and non-empty");
    }
    if (!(p.goal[a] >= p.lower[a] && p.goal[a] <= p.upper[a])) {
      throw std::invalid_argument("CostToGo: the goal is outside the box");
    }
    volume *= extent;
  }
  h_ = p.cell > 0 ? p.cell : (p.robot_radius > 0 ? 0.5 * p.robot_radius : 0.0);
  h_ = std::max(h_, std::pow(volume / static_cast<double>(p.max_cells), 1.0 / dim_));
  origin_ = p.lower;
  for (int a = 0; a < dim_; ++a) {
    n_[a] = std::max(1, static_cast<int>(std::ceil((p.upper[a] - p.lower[a]) / h_)));
    origin_[a] = p.lower[a] + 0.5 * h_;
  }
  if (dim_ == 2) origin_.z() = 0.0;
  const std::int64_t cells = static_cast<std::int64_t>(n_[0]) * n_[1] * n_[2];
  cost_.assign(static_cast<std::size_t>(cells), kInf);
  // Free cells: no static obstacle within the robot radius of the centre.
  std::vector<char> free(static_cast<std::size_t>(cells), 0);
  std::vector<distance::ObstacleDistance> near;
  for (std::int64_t i = 0; i < cells; ++i) {
    free[static_cast<std::size_t>(i)] =
        clearOfStaticObstacles(source, centre(i), p.robot_radius, p.time, p.static_obstacles, near)
            ? 1
            : 0;
  }
  // Dijkstra from the goal's cell (free or not: the goal is where the robot must end).
  using Entry = std::pair<float, std::int64_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
  int g[3];
  cellOf(p.goal, g);
  const std::int64_t start = index(g[0], g[1], g[2]);
  cost_[static_cast<std::size_t>(start)] = 0.0f;
  queue.push({0.0f, start});
  while (!queue.empty()) {
    // (Not a structured binding: C++17 lambdas cannot capture one.)
    const float c = queue.top().first;
    const std::int64_t i = queue.top().second;
    queue.pop();
    if (c > cost_[static_cast<std::size_t>(i)]) continue;
    forNeighbours(i, [&](std::int64_t j, double hop) {
      if (!free[static_cast<std::size_t>(j)]) return;
      const float step = static_cast<float>(hop);
      if (c + step < cost_[static_cast<std::size_t>(j)]) {
        cost_[static_cast<std::size_t>(j)] = c + step;
        queue.push({c + step, j});
      }
    });
  }
}

void CostToGo::cellOf(const Eigen::Vector3d& p, int c[3]) const {
  c[0] = c[1] = c[2] = 0;
  for (int a = 0; a < dim_; ++a) {
    c[a] = std::clamp(static_cast<int>(std::lround((p[a] - origin_[a]) / h_)), 0, n_[a] - 1);
  }
}

void CostToGo::coords(std::int64_t i, int c[3]) const {
  c[0] = static_cast<int>(i % n_[0]);
  c[1] = static_cast<int>((i / n_[0]) % n_[1]);
  c[2] = static_cast<int>(i / (static_cast<std::int64_t>(n_[0]) * n_[1]));
}

Eigen::Vector3d CostToGo::centre(std::int64_t i) const {
  int x[3];
  coords(i, x);
  Eigen::Vector3d c = origin_ + h_ * Eigen::Vector3d(x[0], x[1], x[2]);
  if (dim_ == 2) c.z() = 0.0;
  return c;
}

std::int64_t CostToGo::nearestReached(const Eigen::Vector3d& p) const {
  // The cell of p, else the reached cell nearest it in growing rings (a robot next to a wall
  // sits in a blocked cell).
  int c[3];
  cellOf(p, c);
  const int zr = dim_ == 3 ? 1 : 0;
  const int most = std::max({n_[0], n_[1], n_[2]});
  for (int r = 0; r < most; ++r) {
    std::int64_t best = -1;
    double best_d = std::numeric_limits<double>::infinity();
    for (int dz = -r * zr; dz <= r * zr; ++dz) {
      for (int dy = -r; dy <= r; ++dy) {
        for (int dx = -r; dx <= r; ++dx) {
          if (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) != r) continue;
          const int x = c[0] + dx, y = c[1] + dy, z = c[2] + dz;
          if (x < 0 || y < 0 || z < 0 || x >= n_[0] || y >= n_[1] || z >= n_[2]) continue;
          const std::int64_t i = index(x, y, z);
          if (!std::isfinite(cost_[static_cast<std::size_t>(i)])) continue;
          const double d = (centre(i) - p).norm();
          if (d < best_d) {
            best_d = d;
            best = i;
          }
        }
      }
    }
    if (best >= 0) return best;
  }
  return -1;
}

double CostToGo::cost(const Eigen::Vector3d& p) const {
  const std::int64_t i = nearestReached(p);
  if (i < 0) return std::numeric_limits<double>::infinity();
  return cost_[static_cast<std::size_t>(i)] + (centre(i) - p).norm();
}

Eigen::Vector3d CostToGo::along(const Eigen::Vector3d& p, double distance) const {
  std::int64_t i = nearestReached(p);
  if (i < 0) return p;
  Eigen::Vector3d at = p;
  double left = distance;
  while (left > 0) {
    const Eigen::Vector3d c = centre(i);
    const double hop = (c - at).norm();
    if (hop >= left) return at + (c - at) * (left / hop);
    left -= hop;
    at = c;
    if (cost_[static_cast<std::size_t>(i)] <= 0.0f) return goal_;
    // The neighbour of lowest cost (Dijkstra's predecessor, or one as good).
    std::int64_t next = i;
    float lowest = cost_[static_cast<std::size_t>(i)];
    forNeighbours(i, [&](std::int64_t j, double) {
      if (cost_[static_cast<std::size_t>(j)] < lowest) {
        lowest = cost_[static_cast<std::size_t>(j)];
        next = j;
      }
    });
    if (next == i) return at;  // a local minimum cannot happen in a Dijkstra field but be safe
    i = next;
  }
  return at;
}

}  // namespace posh::graph
