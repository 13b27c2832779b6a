#include "posh/graph/SpaceTimeSearch.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <stdexcept>
#include <string>

namespace posh::graph {

namespace {

using Word = std::uint64_t;
constexpr int kBits = 64;
// Relative slack on the speed limit, for reaches that land exactly on a cell-centre distance
// (3 m/s x 0.05 s over 0.1 m cells): a trajectory 1e-9 faster than the limit is the same one.
constexpr double kReachRounding = 1e-9;
// Decision reuse: bounds are stored as floats, so they are widened by more than a float's
// rounding at the distances of a scene [m].
constexpr double kFloatSlack = 1e-4;
// Decision reuse: how much further than needed a query looks [m], so that a block far from
// every obstacle stays decided for a while (at 1 m/s, 0.5 s).
constexpr double kReuseLookahead = 0.5;

void fail(const std::string& what) {
  throw std::invalid_argument("SpaceTimeSearch: " + what);
}

bool anyBit(const Word* a, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    if (a[i]) return true;
  }
  return false;
}

// Bits x0 .. x0 + s - 1 of a row (s <= 64, x0 a multiple of s), clipped to the row's nx cells.
Word blockMask(int x0, int s, int nx) {
  const int count = std::min(s, nx - x0);
  const Word ones = count >= kBits ? ~Word{0} : ((Word{1} << count) - 1);
  return ones << (x0 % kBits);
}

}  // namespace

SpaceTimeSearch::SpaceTimeSearch(const distance::DistanceSource& source, SpaceTimeOptions options)
    : source_(source), options_(options) {}

template <typename T>
T* SpaceTimeSearch::ZeroedArray<T>::ensure(std::size_t n) {
  if (n > size || !data) {
    data.reset(static_cast<T*>(std::calloc(std::max<std::size_t>(n, 1), sizeof(T))));
    if (!data) throw std::bad_alloc();
    size = std::max<std::size_t>(n, 1);
  }
  return data.get();
}

double SpaceTimeSearch::norm(const Eigen::Vector3d& v) const {
  return dim_ == 3 ? v.norm() : std::hypot(v.x(), v.y());
}

Eigen::Vector3d SpaceTimeSearch::centre(int x, int y, int z) const {
  return origin_ + h_ * Eigen::Vector3d(x, y, dim_ == 3 ? z : 0);
}

bool SpaceTimeSearch::test(const Word* set, int x, int y, int z) const {
  const std::size_t row = static_cast<std::size_t>(z) * n_[1] + y;
  return (set[row * words_per_row_ + x / kBits] >> (x % kBits)) & 1u;
}

double SpaceTimeSearch::layerTime(std::size_t layer) const {
  return problem_->times[layer * static_cast<std::size_t>(m_)];
}

double SpaceTimeSearch::reach(std::size_t layer) const {
  return problem_->max_speed * (layerTime(layer + 1) - layerTime(layer)) * (1.0 + kReachRounding) +
         2.0 * slack_;
}

void SpaceTimeSearch::build(const SpaceTimeProblem& p) {
  if (p.dimension != 2 && p.dimension != 3) fail("dimension must be 2 or 3");
  if (p.dimension != source_.dimension()) {
    fail("problem dimension " + std::to_string(p.dimension) + " differs from the source's " +
         std::to_string(source_.dimension()));
  }
  problem_ = &p;
  dim_ = p.dimension;
  if (p.times.empty()) fail("times is empty");
  for (std::size_t k = 0; k < p.times.size(); ++k) {
    if (!std::isfinite(p.times[k])) fail("times[" + std::to_string(k) + "] is not finite");
    if (k > 0 && !(p.times[k] > p.times[k - 1])) {
      fail("times must increase strictly (times[" + std::to_string(k) + "])");
    }
  }
  if (!(p.max_speed > 0) || !std::isfinite(p.max_speed)) fail("max_speed must be > 0");
  if (!(p.robot_radius >= 0) || !std::isfinite(p.robot_radius)) {
    fail("robot_radius must be >= 0");
  }
  if (!(p.goal_tolerance >= 0) || !std::isfinite(p.goal_tolerance)) {
    fail("goal_tolerance must be >= 0");
  }
  if (p.arrival_stride < 1) fail("arrival_stride must be >= 1");
  const std::size_t K = p.times.size() - 1;
  if (K % static_cast<std::size_t>(p.arrival_stride) != 0) {
    fail("times.size() - 1 must be a multiple of arrival_stride");
  }
  double extent_min = std::numeric_limits<double>::infinity();
  for (int a = 0; a < dim_; ++a) {
    const double extent = p.upper[a] - p.lower[a];
    if (!(extent > 0) || !std::isfinite(extent)) {
      fail("the box is empty along axis " + std::to_string(a));
    }
    extent_min = std::min(extent_min, extent);
  }
  // Cell side: a fraction of the robot radius, or coarser to stay within max_cells.
  const double dt_check = K > 0 ? (p.times.back() - p.times.front()) / static_cast<double>(K) : 1.0;
  double volume = 1.0;
  for (int a = 0; a < dim_; ++a) volume *= p.upper[a] - p.lower[a];
  const double h_cap = std::pow(
      volume / static_cast<double>(std::max<std::size_t>(1, options_.max_cells)), 1.0 / dim_);
  if (!(options_.reach_cells > 0) || !(options_.max_inflation_per_radius >= 0)) {
    fail("reach_cells must be > 0 and max_inflation_per_radius >= 0");
  }
  if (options_.resolution > 0) {
    h_ = options_.resolution;
  } else {
    h_ = std::max(p.robot_radius * options_.cell_per_radius, h_cap);
  }
  m_ = options_.layer_stride;
  if (m_ < 0) fail("layer_stride must be >= 0");
  if (m_ > 0 && p.arrival_stride % m_ != 0) fail("layer_stride must divide arrival_stride");
  if (m_ == 0) {
    // Check times per layer: the fewest whose reach spans reach_cells cells (grid directions
    // then lose little speed) ...
    const auto reach_of = [&](int m) { return p.max_speed * m * dt_check; };
    const auto inflation_of = [&](int m) { return p.max_speed * (m / 2) * dt_check; };
    int m_reach = p.arrival_stride;
    for (int m = 1; m <= p.arrival_stride; ++m) {
      if (p.arrival_stride % m == 0 && reach_of(m) >= options_.reach_cells * h_) {
        m_reach = m;
        break;
      }
    }
    m_ = m_reach;
    // ... unless that inflates by more than max_inflation_per_radius robot radii: then fewer
    // check times and smaller cells, if the cell count allows them.
    const double max_inflation = options_.max_inflation_per_radius * p.robot_radius;
    if (inflation_of(m_reach) > max_inflation * (1 + 1e-9) && options_.resolution <= 0) {
      int m_small = 1;
      for (int m = 1; m < m_reach; ++m) {
        if (p.arrival_stride % m == 0 && inflation_of(m) <= max_inflation * (1 + 1e-9)) {
          m_small = m;
        }
      }
      const double h_small = reach_of(m_small) / options_.reach_cells;
      if (h_small >= h_cap) {
        m_ = m_small;
        h_ = std::min(h_, h_small);
      }
    }
  }
  layer_count_ = K / static_cast<std::size_t>(m_) + 1;
  const bool automatic = !(options_.resolution > 0);
  if (!(h_ > 0) || !std::isfinite(h_)) fail("resolution must be > 0");
  h_ = std::min(h_, extent_min);
  for (;;) {
    // Cell centres on a lattice through the start (clamped into the box), all inside the box.
    double cells = 1.0;
    for (int a = 0; a < 3; ++a) {
      n_[a] = 1;
      start_cell_[a] = 0;
      origin_[a] = a < dim_ ? p.start[a] : 0.0;
      if (a >= dim_) continue;
      const double s = std::clamp(p.start[a], p.lower[a], p.upper[a]);
      const double below = std::floor((s - p.lower[a]) / h_);
      const double above = std::floor((p.upper[a] - s) / h_);
      if (below + above + 1 > 1e6) fail("more than 10^6 cells along axis " + std::to_string(a));
      origin_[a] = s - below * h_;
      start_cell_[a] = static_cast<int>(below);
      n_[a] = static_cast<int>(below + above) + 1;
      cells *= n_[a];
    }
    words_per_row_ = (n_[0] + kBits - 1) / kBits;
    layer_words_ = static_cast<std::size_t>(words_per_row_) * n_[1] * n_[2];
    const double bytes =
        static_cast<double>(layer_count_ + 4) * static_cast<double>(layer_words_) * sizeof(Word);
    if (bytes <= static_cast<double>(options_.max_memory_bytes)) break;
    if (!automatic) {
      fail(std::to_string(layer_count_) + " layers of " + std::to_string(n_[0]) + " x " +
           std::to_string(n_[1]) + (dim_ == 3 ? " x " + std::to_string(n_[2]) : std::string()) +
           " cells of " + std::to_string(h_) +
           " m exceed max_memory_bytes; use a coarser "
           "resolution");
    }
    h_ *= 1.25;
  }
  const int tail = n_[0] % kBits;
  tail_mask_ = tail == 0 ? ~Word{0} : ((Word{1} << tail) - 1);
  const double half_diagonal = 0.5 * h_ * std::sqrt(static_cast<double>(dim_));
  slack_ = options_.bound == SpaceTimeOptions::Bound::Optimistic ? half_diagonal : 0.0;
  any_static_ = std::any_of(p.static_obstacles.begin(), p.static_obstacles.end(),
                            [](char c) { return c != 0; });
  queries_ = 0;

  // Decision reuse: the quadtree's nodes, top blocks of 64 cells (2D: one word per row) or
  // 16 (3D), halving down to single cells.
  top_block_ = dim_ == 2 ? 64 : 16;
  reuse_ = std::isfinite(p.max_obstacle_speed) && p.max_obstacle_speed >= 0;
  appear_ = p.appear_times;
  vanish_ = p.vanish_times;
  std::sort(appear_.begin(), appear_.end());
  std::sort(vanish_.begin(), vanish_.end());
  level_offset_.clear();
  level_dims_.clear();
  std::size_t node_count = 0;
  for (int s = top_block_; s >= 1; s /= 2) {
    level_offset_.push_back(node_count);
    std::size_t level_nodes = 1;
    for (int a = 0; a < 3; ++a) {
      const int n = a < dim_ ? (n_[a] + s - 1) / s : 1;
      level_dims_.push_back(n);
      level_nodes *= static_cast<std::size_t>(n);
    }
    node_count += level_nodes;
  }
  if (reuse_) nodes_.ensure(node_count);
  ++solve_id_;
  // Every layer but the first is written whole before it is read (dilate()).
  layers_ = layer_store_.ensure(layer_count_ * layer_words_);
  std::fill(layers_, layers_ + layer_words_, Word{0});
  static_free_.assign(layer_words_, 0);
  goal_.assign(layer_words_, 0);
  tmp_.assign(layer_words_, 0);
  for (std::size_t row = 0; row < static_cast<std::size_t>(n_[1]) * n_[2]; ++row) {
    Word* r = static_free_.data() + row * words_per_row_;
    std::fill(r, r + words_per_row_, ~Word{0});
    r[words_per_row_ - 1] &= tail_mask_;
  }
  const double goal_ball = p.goal_tolerance + slack_;
  for (int z = 0; z < n_[2]; ++z) {
    for (int y = 0; y < n_[1]; ++y) {
      for (int x = 0; x < n_[0]; ++x) {
        if (norm(centre(x, y, z) - p.goal) <= goal_ball) {
          const std::size_t row = static_cast<std::size_t>(z) * n_[1] + y;
          goal_[row * words_per_row_ + x / kBits] |= Word{1} << (x % kBits);
        }
      }
    }
  }
}

double SpaceTimeSearch::blockDistance(const Eigen::Vector3d& p, double cutoff, double t,
                                      bool static_pass) {
  ++queries_;
  source_.distances(p, cutoff, t, near_);
  double best = std::numeric_limits<double>::infinity();
  for (const auto& entry : near_) {
    const std::vector<char>& flags = problem_->static_obstacles;
    const bool is_static =
        any_static_ && entry.obstacle < flags.size() && flags[entry.obstacle] != 0;
    if (is_static == static_pass) best = std::min(best, entry.distance);
  }
  return best;
}

bool SpaceTimeSearch::anyInBlock(const Word* set, int x0, int y0, int z0, int s) const {
  const Word mask = blockMask(x0, s, n_[0]);
  const int w = x0 / kBits;
  const int z1 = dim_ == 3 ? std::min(z0 + s, n_[2]) : 1;
  const int y1 = std::min(y0 + s, n_[1]);
  for (int z = dim_ == 3 ? z0 : 0; z < z1; ++z) {
    for (int y = y0; y < y1; ++y) {
      const std::size_t row = static_cast<std::size_t>(z) * n_[1] + y;
      if (set[row * words_per_row_ + w] & mask) return true;
    }
  }
  return false;
}

void SpaceTimeSearch::clearBlock(Word* set, int x0, int y0, int z0, int s) const {
  const Word keep = ~blockMask(x0, s, n_[0]);
  const int w = x0 / kBits;
  const int z1 = dim_ == 3 ? std::min(z0 + s, n_[2]) : 1;
  const int y1 = std::min(y0 + s, n_[1]);
  for (int z = dim_ == 3 ? z0 : 0; z < z1; ++z) {
    for (int y = y0; y < y1; ++y) {
      const std::size_t row = static_cast<std::size_t>(z) * n_[1] + y;
      set[row * words_per_row_ + w] &= keep;
    }
  }
}

std::int32_t SpaceTimeSearch::epochOf(double t) const {
  // Present iff from <= t <= until: the present set is constant between such counts.
  const auto appeared = std::upper_bound(appear_.begin(), appear_.end(), t) - appear_.begin();
  const auto vanished = std::lower_bound(vanish_.begin(), vanish_.end(), t) - vanish_.begin();
  return static_cast<std::int32_t>(appeared + vanished);
}

void SpaceTimeSearch::classify(Word* set, double t, double threshold, bool static_pass, int x0,
                               int y0, int z0, int s, int level) {
  // Every cell centre of the block is within rho of the block's centre, and the signed distance
  // is 1-Lipschitz in space (and, with max_obstacle_speed, in time): one query, or the bounds of
  // an earlier one, decides the whole block unless an obstacle's surface passes through it.
  NodeBounds* node = nullptr;
  const double half = 0.5 * (s - 1);
  const double rho = half * h_ * std::sqrt(static_cast<double>(dim_));
  bool query = true;
  if (reuse_ && !static_pass) {
    const int* dims = &level_dims_[3 * static_cast<std::size_t>(level)];
    node = &nodes_.data
                .get()[level_offset_[level] +
                       (static_cast<std::size_t>(z0 / s) * dims[1] + y0 / s) * dims[0] + x0 / s];
    if (node->solve == solve_id_ && node->epoch == epoch_) {
      const double drift = problem_->max_obstacle_speed * std::fabs(t - node->t) + kFloatSlack;
      if (node->lo - drift >= threshold) return;  // all free
      if (node->hi + drift < threshold) {         // all in collision
        clearBlock(set, x0, y0, z0, s);
        return;
      }
      // Undecided by recent bounds: a new query here would be undecided too, most likely, so
      // the children decide (by their own bounds or queries).
      query = s == 1 || drift > rho;
    }
  }
  if (query) {
    const Eigen::Vector3d c =
        origin_ + h_ * Eigen::Vector3d(x0 + half, y0 + half, dim_ == 3 ? z0 + half : 0.0);
    // With reuse, look a little further than needed now, so that the bound lasts.
    const double cutoff = threshold + rho + (node ? kReuseLookahead : 0.0);
    const double d = blockDistance(c, cutoff, t, static_pass);
    if (node) {
      node->lo = static_cast<float>(std::min(d, cutoff) - rho);
      node->hi = d < cutoff ? static_cast<float>(d + rho) : std::numeric_limits<float>::infinity();
      node->t = t;
      node->epoch = epoch_;
      node->solve = solve_id_;
    }
    if (std::min(d, cutoff) >= threshold + rho) return;  // all free
    if (d + rho < threshold) {                           // all in collision
      clearBlock(set, x0, y0, z0, s);
      return;
    }
  }
  const int c_half = s / 2;  // s > 1 here: with rho = 0 one of the two tests above holds
  for (int dz = 0; dz < (dim_ == 3 ? 2 : 1); ++dz) {
    for (int dy = 0; dy < 2; ++dy) {
      for (int dx = 0; dx < 2; ++dx) {
        const int cx = x0 + dx * c_half, cy = y0 + dy * c_half, cz = z0 + dz * c_half;
        if (cx >= n_[0] || cy >= n_[1] || (dim_ == 3 && cz >= n_[2])) continue;
        if (anyInBlock(set, cx, cy, cz, c_half)) {
          classify(set, t, threshold, static_pass, cx, cy, cz, c_half, level + 1);
        }
      }
    }
  }
}

void SpaceTimeSearch::classifyAll(Word* set, double t, double threshold, bool static_pass) {
  const int block = top_block_;
  epoch_ = epochOf(t);
  for (int z = 0; z < (dim_ == 3 ? n_[2] : 1); z += block) {
    for (int y = 0; y < n_[1]; y += block) {
      for (int x = 0; x < n_[0]; x += block) {
        if (anyInBlock(set, x, y, z, block)) {
          classify(set, t, threshold, static_pass, x, y, z, block, 0);
        }
      }
    }
  }
}

void SpaceTimeSearch::dilate(const Word* in, double reach_cells, Word* out) {
  const int m_max = static_cast<int>(std::floor(reach_cells));
  const std::size_t rows = static_cast<std::size_t>(n_[1]) * n_[2];
  const int W = words_per_row_;
  // H_m: each row dilated by m cells along x.
  const std::size_t need = static_cast<std::size_t>(m_max + 1) * layer_words_;
  if (hdil_.size() < need) hdil_.resize(need);
  std::copy(in, in + layer_words_, hdil_.begin());
  for (int m = 1; m <= m_max; ++m) {
    const Word* prev = hdil_.data() + (m - 1) * layer_words_;
    Word* cur = hdil_.data() + m * layer_words_;
    for (std::size_t row = 0; row < rows; ++row) {
      const Word* a = prev + row * W;
      Word* b = cur + row * W;
      for (int w = 0; w < W; ++w) {
        const Word up = (a[w] << 1) | (w > 0 ? a[w - 1] >> (kBits - 1) : 0);
        const Word down = (a[w] >> 1) | (w + 1 < W ? a[w + 1] << (kBits - 1) : 0);
        b[w] = a[w] | up | down;
      }
      b[W - 1] &= tail_mask_;
    }
  }
  std::fill(out, out + layer_words_, 0);
  const double r2 = reach_cells * reach_cells;
  const int mz = dim_ == 3 ? m_max : 0;
  for (int dz = -mz; dz <= mz; ++dz) {
    for (int dy = -m_max; dy <= m_max; ++dy) {
      const double rem = r2 - static_cast<double>(dy * dy + dz * dz);
      if (rem < 0) continue;
      const int m = static_cast<int>(std::floor(std::sqrt(rem)));
      const Word* src = hdil_.data() + static_cast<std::size_t>(m) * layer_words_;
      for (int z = 0; z < n_[2]; ++z) {
        const int sz = z + dz;
        if (sz < 0 || sz >= n_[2]) continue;
        for (int y = 0; y < n_[1]; ++y) {
          const int sy = y + dy;
          if (sy < 0 || sy >= n_[1]) continue;
          const Word* a = src + (static_cast<std::size_t>(sz) * n_[1] + sy) * W;
          Word* b = out + (static_cast<std::size_t>(z) * n_[1] + y) * W;
          for (int w = 0; w < W; ++w) b[w] |= a[w];
        }
      }
    }
  }
}

bool SpaceTimeSearch::intersects(const Word* a, const Word* b) const {
  for (std::size_t i = 0; i < layer_words_; ++i) {
    if (a[i] & b[i]) return true;
  }
  return false;
}

std::vector<Eigen::Vector3d> SpaceTimeSearch::guidedPath(
    const std::vector<Eigen::Vector3d>& guide) const {
  if (!solved_feasible_) throw std::logic_error("SpaceTimeSearch::guidedPath: no feasible solve");
  if (guide.size() != used_layers_) {
    throw std::invalid_argument("SpaceTimeSearch::guidedPath: the guide has " +
                                std::to_string(guide.size()) + " positions, the search " +
                                std::to_string(used_layers_) + " layers");
  }
  std::vector<Eigen::Vector3d> path(used_layers_, problem_->start);
  // Every cell of B_k has a successor in B_k+1, and B_0 holds the start: the walk never stalls.
  for (std::size_t k = 0; k + 1 < used_layers_; ++k) {
    nearestIn(layers_ + (k + 1) * layer_words_, path[k], reach(k), guide[k + 1], path[k + 1]);
  }
  return path;
}

bool SpaceTimeSearch::nearestIn(const Word* set, const Eigen::Vector3d& p, double reach_m,
                                const Eigen::Vector3d& target, Eigen::Vector3d& out) const {
  int lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  for (int a = 0; a < dim_; ++a) {
    lo[a] = std::max(0, static_cast<int>(std::floor((p[a] - reach_m - origin_[a]) / h_)));
    hi[a] = std::min(n_[a] - 1, static_cast<int>(std::ceil((p[a] + reach_m - origin_[a]) / h_)));
  }
  double best = std::numeric_limits<double>::infinity();
  bool found = false;
  for (int z = lo[2]; z <= hi[2]; ++z) {
    for (int y = lo[1]; y <= hi[1]; ++y) {
      for (int x = lo[0]; x <= hi[0]; ++x) {
        if (!test(set, x, y, z)) continue;
        const Eigen::Vector3d c = centre(x, y, z);
        if (norm(c - p) > reach_m) continue;
        const double score = norm(c - target);
        if (score < best) {
          best = score;
          out = c;
          found = true;
        }
      }
    }
  }
  return found;
}

void SpaceTimeSearch::extractPath(const SpaceTimeProblem& p, SpaceTimeResult& result) {
  const std::size_t last = used_layers_ - 1;
  const std::size_t ka = static_cast<std::size_t>(result.arrival_layer / m_);
  std::vector<Eigen::Vector3d>& path = result.path;
  path.assign(used_layers_, p.start);
  result.path_times = result.layer_times;
  // In the goal ball at the arrival, back through predecessors (every cell of B_k+1 has one in
  // B_k), forward through successors (every cell of B_k has one in B_k+1).
  if (ka > 0) {
    const Word* at = layers_ + ka * layer_words_;
    for (std::size_t i = 0; i < layer_words_; ++i) tmp_[i] = at[i] & goal_[i];
    const double anywhere = h_ * (n_[0] + n_[1] + n_[2]);
    if (!nearestIn(tmp_.data(), p.goal, anywhere, p.goal, path[ka])) return;
    for (std::size_t k = ka - 1; k >= 1; --k) {
      nearestIn(layers_ + k * layer_words_, path[k + 1], reach(k), path[k + 1], path[k]);
    }
  }
  for (std::size_t k = ka; k < last; ++k) {
    nearestIn(layers_ + (k + 1) * layer_words_, path[k], reach(k), p.goal, path[k + 1]);
  }
}

SpaceTimeResult SpaceTimeSearch::solve(const SpaceTimeProblem& p) {
  solved_feasible_ = false;
  used_layers_ = 0;
  build(p);
  SpaceTimeResult result;
  result.resolution = h_;
  result.layer_stride = m_;
  result.cells = static_cast<std::int64_t>(n_[0]) * n_[1] * n_[2];
  result.arrival_time = std::numeric_limits<double>::quiet_NaN();
  const auto finish = [&]() {
    result.distance_queries = queries_;
    return result;
  };
  for (int a = 0; a < dim_; ++a) {
    if (!(p.start[a] >= p.lower[a] && p.start[a] <= p.upper[a])) return finish();
  }
  std::size_t last = layer_count_ - 1;  // end_after_arrival may bring it forward
  const bool conservative = options_.bound == SpaceTimeOptions::Bound::Conservative;
  // The check times a layer answers for, with their inflation (see the header).
  const std::size_t m = static_cast<std::size_t>(m_);
  const auto window = [&](std::size_t k, auto&& visit) {
    const double tk = layerTime(k);
    visit(tk, 0.0);
    if (!conservative) return;
    if (k > 0) {
      for (std::size_t i = m / 2 + 1; i < m; ++i) {
        const double t = p.times[(k - 1) * m + i];
        visit(t, p.max_speed * (tk - t));
      }
    }
    if (k < last) {
      for (std::size_t i = 1; i <= m / 2; ++i) {
        const double t = p.times[k * m + i];
        visit(t, p.max_speed * (t - tk));
      }
    }
  };
  const double radius = p.robot_radius - slack_;
  if (any_static_) {
    double inflation = 0.0;
    for (std::size_t k = 0; k <= last; ++k) {
      window(k, [&](double, double e) { inflation = std::max(inflation, e); });
    }
    classifyAll(static_free_.data(), p.times[0], radius + inflation, true);
  }
  // Forward: R_0 = {start}, R_k+1 = dilate(R_k) ∩ Free_k+1.
  const std::size_t stride = static_cast<std::size_t>(p.arrival_stride);
  bool arrived = false;
  std::size_t end_layer = 0;
  for (std::size_t k = 0; k <= last; ++k) {
    Word* cur = layers_ + k * layer_words_;
    if (k == 0) {
      const std::size_t row = static_cast<std::size_t>(start_cell_[2]) * n_[1] + start_cell_[1];
      cur[row * words_per_row_ + start_cell_[0] / kBits] |= Word{1} << (start_cell_[0] % kBits);
    } else {
      dilate(cur - layer_words_, reach(k - 1) / h_, cur);
    }
    for (std::size_t i = 0; i < layer_words_; ++i) cur[i] &= static_free_[i];
    window(k, [&](double t, double e) { classifyAll(cur, t, radius + e, false); });
    if (!anyBit(cur, layer_words_)) return finish();  // nowhere to be at t_k
    if (options_.end_after_arrival > 0 && (k * m) % stride == 0 && intersects(cur, goal_.data())) {
      if (!arrived) {
        // Layers per arrival step: the end must be a layer at which arrivals count.
        const std::size_t q = stride / m;
        const double wanted =
            std::max(static_cast<double>(options_.end_min_layers),
                     std::ceil(options_.end_after_arrival * static_cast<double>(k)));
        end_layer = std::max(k, static_cast<std::size_t>(std::ceil(wanted / q)) * q);
        arrived = true;
      }
      // The first arrival layer from the wanted end on (an obstacle may cover the goal then).
      if (k >= end_layer) {
        last = k;
        break;
      }
    }
  }
  used_layers_ = last + 1;
  result.layer_times.resize(used_layers_);
  for (std::size_t k = 0; k < used_layers_; ++k) result.layer_times[k] = layerTime(k);
  // Backward: B_last = R_last ∩ Goal, B_k = R_k ∩ dilate(B_k+1), in place.
  Word* end = layers_ + last * layer_words_;
  for (std::size_t i = 0; i < layer_words_; ++i) end[i] &= goal_[i];
  if (!anyBit(end, layer_words_)) return finish();
  result.feasible = true;
  solved_feasible_ = true;
  std::size_t earliest = last;  // times.size() - 1 is a multiple of the stride
  for (std::size_t k = last; k-- > 0;) {
    Word* cur = layers_ + k * layer_words_;
    dilate(cur + layer_words_, reach(k) / h_, tmp_.data());
    for (std::size_t i = 0; i < layer_words_; ++i) cur[i] &= tmp_[i];
    if ((k * m) % stride == 0 && intersects(cur, goal_.data())) earliest = k;
  }
  result.arrival_layer = static_cast<int>(earliest * m);
  result.arrival_time = p.times[earliest * m];
  if (options_.path) extractPath(p, result);
  return finish();
}

}  // namespace posh::graph
