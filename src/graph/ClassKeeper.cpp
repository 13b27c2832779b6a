#include "posh/graph/ClassKeeper.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace posh::graph {

namespace {

using Eigen::Vector2d;
using homotopy::Word;

// At most this many times N_I chains are alive after a regrowth: grown chains add to the
// solve's cost, and pruning removes chains only as the root moves past their cross edges, so
// a new class replaces a chain that repeats a kept one. On forest_01 (prediction
// constant_velocity) a cap of 2 N_I tripled the replan median; N_I left it unchanged.
constexpr int kChainCapFactor = 1;
// Per kept class, the obstacles nearest its path that a candidate goes around on the other side.
constexpr int kNearObstacles = 2;
// Half-ellipse candidates: minor radii as multiples of ellipse_ratio x half the remaining
// distance (0 = the straight line), wider than the construction's [-1, 1] so that they can
// pass outside the chains that are left.
constexpr double kEllipseWidths[] = {-1.5, -1.0, -0.5, 0.0, 0.5, 1.0, 1.5};
// Score of a candidate: its length plus this times the sum over its points of how far each is
// inside the robot radius + safety distance of an obstacle [m].
constexpr double kPenetrationWeight = 10.0;
// At least this many chain nodes between the root and the goal for a grown chain to be worth
// its factors.
constexpr int kMinGrownNodes = 2;

Vector2d position(const TrajectoryGraph& g, int node) {
  return g.problem().value(node).head<2>();
}

// The chain's own root-to-goal path: from its first alive node back to the root along the first
// alive in-edge of each node (every alive node is reachable from the root, so this ends there),
// then along the chain to the goal. Empty when the chain is gone.
void chainPath(const TrajectoryGraph& g, int chain, std::vector<int>& nodes,
               std::vector<Vector2d>& poly) {
  const ChainGraph& t = g.topology();
  t.aliveChainNodes(chain, nodes);
  poly.clear();
  if (nodes.empty()) return;
  int n = nodes.front();
  while (n != t.root()) {
    int previous = -1;
    for (int e : t.node(n).in_edges) {
      const GraphEdge& edge = t.edge(e);
      if (edge.alive && t.node(edge.from).alive) {
        previous = edge.from;
        break;
      }
    }
    if (previous < 0) {  // not reachable from the root: no root-to-goal path
      poly.clear();
      return;
    }
    n = previous;
    poly.push_back(position(g, n));
  }
  std::reverse(poly.begin(), poly.end());
  for (int m : nodes) poly.push_back(position(g, m));
  poly.push_back(position(g, t.goal()));
}

bool contains(const std::vector<Word>& words, const Word& w) {
  return std::find(words.begin(), words.end(), w) != words.end();
}

int distinctCount(const std::vector<Word>& words) {
  int count = 0;
  for (std::size_t i = 0; i < words.size(); ++i) {
    if (std::find(words.begin(), words.begin() + static_cast<std::ptrdiff_t>(i), words[i]) ==
        words.begin() + static_cast<std::ptrdiff_t>(i)) {
      ++count;
    }
  }
  return count;
}

// Closest point of a polyline to c.
Vector2d closestPoint(const std::vector<Vector2d>& poly, const Vector2d& c) {
  Vector2d best = poly.front();
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < poly.size(); ++i) {
    const Vector2d ab = poly[i + 1] - poly[i];
    const double len2 = ab.squaredNorm();
    const double s = len2 > 0 ? std::clamp((c - poly[i]).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const Vector2d q = poly[i] + s * ab;
    const double d = (q - c).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = q;
    }
  }
  return best;
}

// `count` + 1 points at equal arc-length fractions of the polyline a -> via -> b.
std::vector<Vector2d> alongVia(const Vector2d& a, const Vector2d& via, const Vector2d& b,
                               int count) {
  const double l1 = (via - a).norm(), l2 = (b - via).norm();
  std::vector<Vector2d> out;
  out.reserve(static_cast<std::size_t>(count) + 1);
  for (int i = 0; i <= count; ++i) {
    const double s = (l1 + l2) * i / count;
    if (s <= l1 && l1 > 0)
      out.push_back(a + (s / l1) * (via - a));
    else
      out.push_back(l2 > 0 ? Vector2d(via + ((s - l1) / l2) * (b - via)) : b);
  }
  out.front() = a;
  out.back() = b;
  return out;
}

double meanOffset(const std::vector<Vector2d>& poly, const Vector2d& origin,
                  const Vector2d& normal) {
  double sum = 0.0;
  for (const auto& p : poly) sum += (p - origin).dot(normal);
  return poly.empty() ? 0.0 : sum / static_cast<double>(poly.size());
}

}  // namespace

void ClassKeeper::reset() {
  stats_ = {};
  last_classes_ = -1;
  steps_since_attempt_ = 0;
}

void ClassKeeper::chainSignatures(const TrajectoryGraph& graph,
                                  const std::vector<Vector2d>& centres, std::vector<Word>& words,
                                  std::vector<int>& chains) {
  words.clear();
  chains.clear();
  if (!graph.built() || graph.dimension() != 2) return;
  std::vector<int> nodes;
  std::vector<Vector2d> poly;
  for (int c = 0; c < graph.topology().chains(); ++c) {
    chainPath(graph, c, nodes, poly);
    if (poly.size() < 2) continue;
    words.push_back(homotopy::signature(poly, centres));
    chains.push_back(c);
  }
}

const ClassStats& ClassKeeper::update(TrajectoryGraph& graph, bool regrow_allowed) {
  stats_ = {};
  ++steps_since_attempt_;
  if (!graph.built() || graph.dimension() != 2 || graph.atGoal() || !graph.classObstacles(discs_)) {
    last_classes_ = -1;
    return stats_;
  }
  centres_.clear();
  for (const auto& d : discs_) centres_.push_back(d.centre.head<2>());
  chainSignatures(graph, centres_, words_, chains_);
  stats_.surviving = distinctCount(words_);
  stats_.classes = stats_.available = stats_.surviving;
  const TrajectoryGraphSettings& s = graph.settings();
  const int nodes_left = s.support_states - 1 - graph.rootLayer();
  const bool due = stats_.surviving < last_classes_ || steps_since_attempt_ >= s.regrow_period;
  if (regrow_allowed && s.keep_classes && stats_.surviving < s.chains && due &&
      nodes_left >= kMinGrownNodes) {
    stats_.attempted = true;
    steps_since_attempt_ = 0;
    regrow(graph, words_, chains_);
  }
  last_classes_ = stats_.classes;
  return stats_;
}

void ClassKeeper::regrow(TrajectoryGraph& graph, const std::vector<Word>& words,
                         const std::vector<int>& chains) {
  const TrajectoryGraphSettings& s = graph.settings();
  const ChainGraph& topo = graph.topology();
  const int m = s.support_states - graph.rootLayer();  // edges from the root to the goal
  const Vector2d p0 = position(graph, topo.root());
  const Vector2d goal = position(graph, topo.goal());
  const Vector2d axis = goal - p0;
  const double length = axis.norm();
  if (!(length > 1e-9)) return;
  const Vector2d u = axis / length;
  const Vector2d normal(-u.y(), u.x());
  const double half = 0.5 * length;
  const Vector2d mid = p0 + 0.5 * axis;
  const int alive = static_cast<int>(chains.size());
  int room_cap = kChainCapFactor * s.chains - alive;

  // Candidate initial paths, one point per layer from the root to the goal.
  std::vector<Candidate> candidates;
  for (const double w : kEllipseWidths) {
    const double b = w * s.ellipse_ratio * half;
    Candidate c;
    c.points.reserve(static_cast<std::size_t>(m) + 1);
    for (int i = 0; i <= m; ++i) {
      const double theta = M_PI * i / m;
      c.points.push_back(mid - half * std::cos(theta) * u + b * std::sin(theta) * normal);
    }
    c.points.front() = p0;
    c.points.back() = goal;
    candidates.push_back(std::move(c));
  }
  // Around the obstacles nearest each kept class's path, on their other side.
  const double clearance = s.robot_radius + s.safety_distance;
  std::vector<int> nodes;
  std::vector<Vector2d> poly;
  std::vector<std::vector<Vector2d>> paths(chains.size());
  for (std::size_t i = 0; i < chains.size(); ++i) {
    chainPath(graph, chains[i], nodes, paths[i]);
    // One representative per class.
    if (std::find(words.begin(), words.begin() + static_cast<std::ptrdiff_t>(i), words[i]) !=
        words.begin() + static_cast<std::ptrdiff_t>(i)) {
      continue;
    }
    std::vector<std::pair<double, std::size_t>> near;  // (gap to the disc [m], obstacle)
    for (std::size_t k = 0; k < centres_.size(); ++k) {
      const double gap =
          (closestPoint(paths[i], centres_[k]) - centres_[k]).norm() - discs_[k].radius;
      near.emplace_back(gap, k);
    }
    const std::size_t keep = std::min<std::size_t>(kNearObstacles, near.size());
    std::partial_sort(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(keep), near.end());
    for (std::size_t j = 0; j < keep; ++j) {
      const std::size_t k = near[j].second;
      const Vector2d& c = centres_[k];
      const Vector2d q = closestPoint(paths[i], c);
      // From the path the obstacle lies along `dir`: the other side is beyond its centre.
      Vector2d dir = c - q;
      dir = dir.norm() > 1e-9 ? Vector2d(dir.normalized()) : normal;
      const Vector2d via = c + (discs_[k].radius + clearance) * dir;
      Candidate cand;
      cand.points = alongVia(p0, via, goal, m);
      candidates.push_back(std::move(cand));
    }
  }

  // The search's way nearest each candidate replaces it where that way is in the candidate's
  // own class: the class then starts collision-free under the prediction. A way in another
  // class leaves the candidate as it is, as at a build (§4.1): a class the prediction blocks now
  // stays an alternative (taking every way cost the tuning forests a third of a class late in
  // an episode).
  if (way_finder_ && !candidates.empty()) {
    std::vector<std::vector<Eigen::VectorXd>> guides(candidates.size()), ways;
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      guides[i].reserve(candidates[i].points.size());
      for (const auto& p : candidates[i].points) guides[i].emplace_back(Eigen::VectorXd(p));
    }
    if (way_finder_(guides, ways) && ways.size() == candidates.size()) {
      for (std::size_t i = 0; i < candidates.size(); ++i) {
        if (ways[i].size() != candidates[i].points.size()) continue;
        way_points_.clear();
        for (const auto& q : ways[i]) way_points_.push_back(q.head<2>());
        if (homotopy::signature(way_points_, centres_) !=
            homotopy::signature(candidates[i].points, centres_)) {
          continue;
        }
        candidates[i].points.swap(way_points_);
      }
    }
  }
  // Signatures; only new classes are scored (a distance query per point).
  const distance::DistanceSource& source = graph.source();
  int distinct_new = 0;
  std::vector<Word> new_words;
  std::vector<Candidate*> usable;
  for (Candidate& c : candidates) {
    c.word = homotopy::signature(c.points, centres_);
    if (contains(words, c.word)) continue;
    if (!contains(new_words, c.word)) {
      new_words.push_back(c.word);
      ++distinct_new;
    }
    double len = 0.0, penetration = 0.0;
    for (int i = 1; i <= m; ++i) len += (c.points[i] - c.points[i - 1]).norm();
    for (int i = 1; i < m; ++i) {
      const double t = graph.time() + (s.time_aware ? i * s.dt : 0.0);
      const Eigen::Vector3d p(c.points[i].x(), c.points[i].y(), 0.0);
      penetration += std::max(0.0, clearance - (source.minDistance(p, t) - s.robot_radius));
    }
    c.score = len + kPenetrationWeight * penetration;
    c.offset = meanOffset(c.points, p0, normal);
    usable.push_back(&c);
  }
  // Room for the new classes within the chain cap: chains that repeat a kept class go first,
  // the newest first (the older ones have been optimised longer), never the root's own chain,
  // nor one that others are reached through, nor one the class hysteresis holds
  // (TrajectoryGraph::incumbentUses): with switch_margin > 0 the committed path's class is
  // kept over regrowing a missing class when the cap is full.
  const int want = std::min(s.chains - stats_.surviving, distinct_new);
  std::vector<char> removed(chains.size(), 0);
  if (want > room_cap) {
    const int root_chain = topo.node(topo.root()).chain;
    std::vector<char> keeper(chains.size(), 0);
    for (std::size_t i = 0; i < chains.size(); ++i) {
      std::size_t first = i;
      for (std::size_t j = 0; j < chains.size(); ++j) {
        if (words[j] == words[i]) {
          if (chains[j] == root_chain) {
            first = j;
            break;
          }
          first = std::min(first, j);
        }
      }
      keeper[first] = 1;
    }
    for (std::size_t i = chains.size(); i-- > 0 && want > room_cap;) {
      if (keeper[i] || graph.incumbentUses(chains[i]) || !topo.chainRemovable(chains[i])) continue;
      graph.removeChain(chains[i]);
      removed[i] = 1;
      ++room_cap;
    }
  }
  const int room = std::min(want, room_cap);
  stats_.available = stats_.surviving + std::max(0, std::min(distinct_new, room_cap));
  std::stable_sort(usable.begin(), usable.end(),
                   [](const Candidate* a, const Candidate* b) { return a->score < b->score; });

  // Lateral order of the chains, for the new chains' cross edges.
  std::vector<std::pair<double, int>> offsets;  // (offset [m], chain)
  for (std::size_t i = 0; i < chains.size(); ++i) {
    if (!removed[i]) offsets.emplace_back(meanOffset(paths[i], p0, normal), chains[i]);
  }
  std::vector<Word> taken;
  for (const Candidate* c : usable) {
    if (stats_.grown >= room) break;
    if (contains(taken, c->word)) continue;
    taken.push_back(c->word);
    // Neighbours: the nearest chain on each side.
    int below = -1, above = -1;
    double below_off = -std::numeric_limits<double>::infinity();
    double above_off = std::numeric_limits<double>::infinity();
    for (const auto& [off, chain] : offsets) {
      if (off <= c->offset && off > below_off) {
        below_off = off;
        below = chain;
      } else if (off > c->offset && off < above_off) {
        above_off = off;
        above = chain;
      }
    }
    std::vector<int> neighbours;
    if (below >= 0) neighbours.push_back(below);
    if (above >= 0) neighbours.push_back(above);
    std::vector<Eigen::VectorXd> positions;
    positions.reserve(c->points.size());
    for (const auto& p : c->points) positions.emplace_back(Eigen::VectorXd(p));
    const ChainGraph::Added added = graph.addChain(positions, neighbours);
    offsets.emplace_back(c->offset, added.chain);
    ++stats_.grown;
  }
  // Counted again: a removed chain may have carried another's connection to the root.
  chainSignatures(graph, centres_, words_, chains_);
  stats_.classes = distinctCount(words_);
}

int ClassKeeper::rescue(TrajectoryGraph& graph,
                        const std::vector<Eigen::VectorXd>& layer_positions) {
  const ChainGraph& topo = graph.topology();
  const int root_chain = topo.node(topo.root()).chain;
  std::vector<int> nodes;
  int alive = 0, victim = -1, victim_blocked = -1;
  for (int c = 0; c < topo.chains(); ++c) {
    topo.aliveChainNodes(c, nodes);
    if (nodes.empty()) continue;
    ++alive;
    if (c == root_chain || graph.incumbentUses(c) || !topo.chainRemovable(c)) continue;
    int blocked = 0;
    for (int n : nodes) {
      for (int e : topo.node(n).in_edges) {
        if (topo.edge(e).alive && !graph.edgeFeasible(e)) ++blocked;
      }
    }
    if (blocked >= victim_blocked) {  // ties: the newest
      victim_blocked = blocked;
      victim = c;
    }
  }
  if (alive >= kChainCapFactor * graph.settings().chains && victim >= 0) {
    graph.removeChain(victim);
  }
  const ChainGraph::Added added = graph.addChain(layer_positions, {});
  ++stats_.grown;
  stats_.rescued = true;
  return added.chain;
}

}  // namespace posh::graph
