#pragma once
/// @file
/// Space-time feasibility search ("the limit", docs/design.md §9.1): does a collision-free
/// trajectory exist from a start to a goal ball, for a disc / sphere robot with a speed limit,
/// among obstacles whose signed distances at any time a distance::DistanceSource gives, checked
/// at a given list of times? It answers feasible and the earliest arrival in the goal ball, and
/// optionally one such trajectory.
///
/// Method: reachable-set propagation on a uniform grid of cell centres (the start is one of
/// them), one bitset per layer; a layer is every m-th check time (m = layer_stride):
/// R_0 = {start}, R_k+1 = dilate(R_k, v (t_k+1 - t_k)) ∩ Free_k+1, then backwards B_K = R_K ∩ Goal,
/// B_k = R_k ∩ dilate(B_k+1): B_k holds exactly the cells on grid trajectories that end in the
/// goal. Between layers the robot moves straight; a check time between two layers is at most
/// v |t - t_layer| from the nearer layer's cell, so Free_k asks, at each check time t nearer to
/// layer k than to its neighbours, for a signed distance >= radius + v |t - t_k| (inflation by
/// the distance covered between checks). Free is decided per cell centre; blocks of cells are
/// decided by one query at the block centre where the distance's 1-Lipschitz bound allows (a
/// quadtree / octree), so only cells near an obstacle's surface cost a query of their own.
/// Obstacles the caller declares static are evaluated once.
///
/// Bounds: with Bound::Conservative every trajectory found is real (cell centres at the layer
/// times, straight segments in between, never faster than the speed limit, every check time
/// collision-free), so "feasible" is proven and the arrival time is an upper bound on the
/// earliest; trajectories that need positions off the centres, or closer passes than the
/// inflation allows, may be missed. Bound::Optimistic checks the layer times only, relaxes the
/// free test, the reach and the goal ball by the cell's half-diagonal, so that every real
/// trajectory maps to a grid one: "infeasible" is proven and the arrival is a lower bound.
///
/// Not thread-safe (scratch buffers; the DistanceSource is not either): one per thread. After
/// the first solve() of a given size, solve() allocates only when the grid or layer count grows.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <memory>
#include <vector>

#include "posh/distance/DistanceSource.h"

namespace posh::graph {

/// The question.
struct SpaceTimeProblem {
  int dimension = 2;                                ///< 2 or 3 (the source's dimension)
  Eigen::Vector3d lower = Eigen::Vector3d::Zero();  ///< workspace box [m] (z ignored in 2D)
  Eigen::Vector3d upper = Eigen::Vector3d::Ones();  ///< [m]
  Eigen::Vector3d start = Eigen::Vector3d::Zero();  ///< position at times[0] [m]
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();   ///< [m]
  double goal_tolerance = 0.0;                      ///< goal ball radius [m], >= 0
  double robot_radius = 0.0;                        ///< free iff signed distance >= this [m]
  double max_speed = 0.0;                           ///< speed limit [m/s], > 0
  /// Check times [s], strictly increasing; times[0] is the start's time. The robot must be in
  /// the goal ball at times.back().
  std::vector<double> times;
  /// Arrivals count at check times k with k % arrival_stride == 0 (an episode checked at several
  /// samples per control step: its number of samples). times.size() - 1 must be a multiple.
  int arrival_stride = 1;
  /// Optional: static_obstacles[i] != 0 says obstacle i's distance never changes with time
  /// (evaluated once at times[0]). Obstacles beyond its size are moving.
  std::vector<char> static_obstacles;
  /// Optional: a bound on the moving obstacles' speed [m/s] (translation only, no rotation), so
  /// that a signed distance known at one time bounds it at nearby times and a decision is
  /// reused until the bound no longer decides it. Infinite: every check time is queried.
  double max_obstacle_speed = std::numeric_limits<double>::infinity();
  /// With max_obstacle_speed: the times [s] at which an obstacle appears (present from t on)
  /// and disappears (present up to t, gone after), where distances jump; decisions are not
  /// reused across them. Any order.
  std::vector<double> appear_times, vanish_times;
};

struct SpaceTimeOptions {
  enum class Bound { Conservative, Optimistic };
  Bound bound = Bound::Conservative;
  /// Check times per layer (a divisor of the problem's arrival_stride); 0: the fewest whose
  /// reach v m dt spans reach_cells cells, unless that inflates by more than
  /// max_inflation_per_radius robot radii (v (m / 2) dt): then fewer and, with resolution 0,
  /// smaller cells that keep the reach, if max_cells allows them.
  int layer_stride = 0;
  /// Cell side [m]; 0: cell_per_radius robot radii, coarser if the layer would have more than
  /// max_cells cells or the layers would exceed max_memory_bytes.
  double resolution = 0.0;
  double cell_per_radius = 0.25;
  /// A reach of 3 cells keeps the worst grid direction near 90 % of the speed limit.
  double reach_cells = 3.0;
  double max_inflation_per_radius = 0.5;
  /// Return one trajectory (SpaceTimeResult::path).
  bool path = false;
  /// > 0: the search ends soon after the earliest arrival instead of at times.back(): at the
  /// first arrival layer k_a, the wanted end becomes max(end_min_layers, ceil(end_after_arrival
  /// k_a)), and the search ends at the first arrival layer from there on where the goal ball is
  /// reachable (at times.back() at the latest); the answer is for that end. A planner sizes its
  /// graph with it.
  double end_after_arrival = 0.0;
  int end_min_layers = 0;
  /// With resolution 0: cells per layer at most (the cell side grows to fit).
  std::size_t max_cells = std::size_t{1} << 18;
  /// Refuse problems whose layers would need more memory than this [bytes].
  std::size_t max_memory_bytes = std::size_t{1} << 30;
};

struct SpaceTimeResult {
  bool feasible = false;
  /// Earliest check time (at an arrival layer) at which a feasible trajectory is in the goal
  /// ball [s]; NaN when infeasible.
  double arrival_time = 0.0;
  int arrival_layer = -1;  ///< its index into times; -1 when infeasible
  /// With SpaceTimeOptions::path and feasible: one position per layer (cell centres, the
  /// first the start) at path_times, in the goal ball at arrival_time and at the end.
  std::vector<Eigen::Vector3d> path;
  std::vector<double> path_times;  ///< [s]
  /// Times of the layers searched [s] (with end_after_arrival, fewer than the problem's).
  std::vector<double> layer_times;
  double resolution = 0.0;            ///< cell side used [m]
  int layer_stride = 1;               ///< check times per layer used
  std::int64_t cells = 0;             ///< cells per layer
  std::int64_t distance_queries = 0;  ///< DistanceSource::distances() calls
};

class SpaceTimeSearch {
 public:
  /// Keeps a reference to `source`, which must outlive this object.
  explicit SpaceTimeSearch(const distance::DistanceSource& source, SpaceTimeOptions options = {});

  /// @throws std::invalid_argument for a bad problem (non-increasing or non-finite times, a
  /// dimension other than the source's, an empty box, a non-positive speed, ...) or one over
  /// max_memory_bytes, naming the field.
  SpaceTimeResult solve(const SpaceTimeProblem& problem);

  /// After a feasible solve() (and before the next; the problem it was given must still exist),
  /// one more trajectory of the solution set,
  /// kept near `guide` (a position per layer of the result's layer_times, e.g. a chain's
  /// initial shape): forwards from the start, each layer's position is the cell of the set
  /// (cells on trajectories that end in the goal ball) within reach of the previous one that is
  /// nearest to the guide's. It always reaches the goal ball at the last layer.
  /// @throws std::logic_error without a feasible solve, std::invalid_argument for a guide of
  /// another length.
  std::vector<Eigen::Vector3d> guidedPath(const std::vector<Eigen::Vector3d>& guide) const;

 private:
  using Word = std::uint64_t;

  void build(const SpaceTimeProblem& problem);
  void dilate(const Word* in, double reach_cells, Word* out);
  // Clears the cells of `set` (within the block of side s at x0, y0, z0) whose centre is closer
  // than `threshold` [m] to an obstacle of the given kind at time t.
  void classify(Word* set, double t, double threshold, bool static_pass, int x0, int y0, int z0,
                int s, int level);
  void classifyAll(Word* set, double t, double threshold, bool static_pass);
  double blockDistance(const Eigen::Vector3d& p, double cutoff, double t, bool static_pass);
  bool anyInBlock(const Word* set, int x0, int y0, int z0, int s) const;
  void clearBlock(Word* set, int x0, int y0, int z0, int s) const;
  bool intersects(const Word* a, const Word* b) const;
  Eigen::Vector3d centre(int x, int y, int z) const;
  double norm(const Eigen::Vector3d& v) const;  // over the problem's dimensions
  bool test(const Word* set, int x, int y, int z) const;
  void extractPath(const SpaceTimeProblem& problem, SpaceTimeResult& result);
  double reach(std::size_t layer) const;  // layer -> layer + 1 [m]
  double layerTime(std::size_t layer) const;
  // The centre of a cell of `set` within `reach_m` of p that is nearest to `target`; false if
  // there is none.
  bool nearestIn(const Word* set, const Eigen::Vector3d& p, double reach_m,
                 const Eigen::Vector3d& target, Eigen::Vector3d& out) const;

  const distance::DistanceSource& source_;
  SpaceTimeOptions options_;
  // Set by build().
  const SpaceTimeProblem* problem_ = nullptr;
  int dim_ = 2;
  int n_[3] = {1, 1, 1};
  int words_per_row_ = 1;
  std::size_t layer_words_ = 0;
  std::size_t layer_count_ = 0;  // K / m + 1
  std::size_t used_layers_ = 0;  // layers of the last solve (end_after_arrival: fewer)
  bool solved_feasible_ = false;
  int m_ = 1;           // check times per layer
  double h_ = 0.0;      // cell side [m]
  double slack_ = 0.0;  // optimistic half-diagonal, 0 when conservative [m]
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();  // centre of cell (0, 0, 0) [m]
  int start_cell_[3] = {0, 0, 0};
  Word tail_mask_ = ~Word{0};
  bool any_static_ = false;
  std::int64_t queries_ = 0;
  // Decision reuse (max_obstacle_speed): per quadtree node, the bounds [lo, hi] on the moving
  // obstacles' signed distance over its cells at time t, valid while the set of present
  // obstacles is that of `epoch`.
  struct NodeBounds {
    float lo, hi;         // widened by kFloatSlack when used [m]
    double t;             // [s]
    std::int32_t epoch;   // of the present set at t
    std::uint32_t solve;  // solve() that wrote it; others are unknown (0: never written)
  };
  // Zero-filled on allocation (calloc: pages the search never touches cost nothing), reused by
  // later solves of the same size or smaller.
  template <typename T>
  struct ZeroedArray {
    struct Free {
      void operator()(T* p) const { std::free(p); }
    };
    std::unique_ptr<T, Free> data;
    std::size_t size = 0;
    T* ensure(std::size_t n);  // at least n elements; contents kept only if not grown
  };
  ZeroedArray<NodeBounds> nodes_;
  std::uint32_t solve_id_ = 0;
  std::vector<std::size_t> level_offset_;  // first node of each level
  std::vector<int> level_dims_;            // 3 per level: nodes along x, y, z
  int top_block_ = 64;
  bool reuse_ = false;
  std::int32_t epoch_ = 0;               // of the time being classified
  std::vector<double> appear_, vanish_;  // sorted
  std::int32_t epochOf(double t) const;
  // Scratch.
  ZeroedArray<Word> layer_store_;  // R_k, overwritten by B_k backwards
  Word* layers_ = nullptr;
  std::vector<Word> static_free_;  // cells free of the static obstacles
  std::vector<Word> goal_;         // cells in the goal ball
  std::vector<Word> hdil_;         // horizontal dilations H_0 .. H_M of one layer
  std::vector<Word> tmp_;          // one layer
  std::vector<distance::ObstacleDistance> near_;
};

}  // namespace posh::graph
