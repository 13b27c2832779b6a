#include "posh/graph/ChainGraph.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace posh::graph {

ChainGraph::ChainGraph(int chains, int layers, double interconnect_ratio)
    : chains_(chains), layers_(layers), interconnect_ratio_(interconnect_ratio) {
  if (chains < 1) throw std::invalid_argument("ChainGraph: chains must be >= 1");
  if (layers < 2) throw std::invalid_argument("ChainGraph: layers must be >= 2");
  if (!(interconnect_ratio >= 0.0 && interconnect_ratio <= 1.0)) {
    throw std::invalid_argument("ChainGraph: interconnect_ratio must be in [0, 1]");
  }
  const int inner = layers - 1;
  nodes_.reserve(2 + static_cast<std::size_t>(chains) * inner);
  root_ = 0;
  nodes_.push_back({0, -1, true, {}, {}});
  chain_nodes_.assign(static_cast<std::size_t>(chains) * inner, -1);
  for (int c = 0; c < chains; ++c) {
    for (int j = 1; j <= inner; ++j) {
      chain_nodes_[c * inner + (j - 1)] = static_cast<int>(nodes_.size());
      nodes_.push_back({j, c, true, {}, {}});
    }
  }
  goal_ = static_cast<int>(nodes_.size());
  nodes_.push_back({layers, -1, true, {}, {}});

  for (int c = 0; c < chains; ++c) {
    addEdge(root_, chainNode(c, 1), false);
    for (int j = 1; j < inner; ++j) addEdge(chainNode(c, j), chainNode(c, j + 1), false);
    addEdge(chainNode(c, inner), goal_, false);
  }
  // Cross edges at the layers j where floor(j * R_I) steps up: R_I = 1 every layer, 0.5 every
  // other one, 0 none. Both ends must be chain nodes: 1 <= j and j + 1 <= N - 1.
  for (int j = 1; j + 1 <= inner; ++j) {
    if (!crossLayer(j)) continue;
    for (int c = 0; c + 1 < chains; ++c) {
      addEdge(chainNode(c, j), chainNode(c + 1, j + 1), true);
      addEdge(chainNode(c + 1, j), chainNode(c, j + 1), true);
    }
  }
}

bool ChainGraph::crossLayer(int j) const {
  return std::floor(j * interconnect_ratio_ + 1e-9) >
         std::floor((j - 1) * interconnect_ratio_ + 1e-9);
}

ChainGraph::Added ChainGraph::addChain(const std::vector<int>& neighbours) {
  const int inner = layers_ - 1;
  const int first = nodes_[root_].layer + 1;
  if (first > inner) {
    throw std::invalid_argument(
        "ChainGraph::addChain: no layer left between the root and the goal");
  }
  for (int b : neighbours) {
    if (b < 0 || b >= chains_) {
      throw std::invalid_argument("ChainGraph::addChain: neighbour " + std::to_string(b) +
                                  " is not a chain");
    }
  }
  Added added;
  added.chain = chains_++;
  chain_nodes_.resize(static_cast<std::size_t>(chains_) * inner, -1);
  for (int j = first; j <= inner; ++j) {
    const int n = static_cast<int>(nodes_.size());
    chain_nodes_[added.chain * inner + (j - 1)] = n;
    nodes_.push_back({j, added.chain, true, {}, {}});
    added.nodes.push_back(n);
  }
  added.edges.push_back(addEdge(root_, added.nodes.front(), false));
  for (std::size_t i = 0; i + 1 < added.nodes.size(); ++i) {
    added.edges.push_back(addEdge(added.nodes[i], added.nodes[i + 1], false));
  }
  added.edges.push_back(addEdge(added.nodes.back(), goal_, false));
  auto alive = [this](int n) { return n >= 0 && nodes_[n].alive; };
  for (int j = first; j + 1 <= inner; ++j) {
    if (!crossLayer(j)) continue;
    const int mine = chainNode(added.chain, j);
    const int mine_next = chainNode(added.chain, j + 1);
    for (int b : neighbours) {
      if (alive(chainNode(b, j + 1)))
        added.edges.push_back(addEdge(mine, chainNode(b, j + 1), true));
      if (alive(chainNode(b, j))) added.edges.push_back(addEdge(chainNode(b, j), mine_next, true));
    }
  }
  return added;
}

ChainGraph::Extended ChainGraph::extendGoal() {
  if (root_ == goal_) throw std::logic_error("ChainGraph::extendGoal: the root is the goal");
  const int n_old = layers_;
  const int inner_old = n_old - 1;
  const int inner = n_old;
  // The chain-node table gets one more layer per chain.
  std::vector<int> table(static_cast<std::size_t>(chains_) * inner, -1);
  for (int c = 0; c < chains_; ++c) {
    for (int j = 1; j <= inner_old; ++j) {
      table[static_cast<std::size_t>(c) * inner + (j - 1)] =
          chain_nodes_[static_cast<std::size_t>(c) * inner_old + (j - 1)];
    }
  }
  chain_nodes_.swap(table);
  layers_ = n_old + 1;
  nodes_[goal_].layer = layers_;
  Extended out;
  // Along the chains: (c, N - 1) -> goal becomes (c, N - 1) -> (c, N) -> goal.
  std::vector<int> last(static_cast<std::size_t>(chains_), -1);  // the chain's node at N - 1
  for (int c = 0; c < chains_; ++c) {
    int into_goal = -1;
    const int prev = chainNode(c, inner_old);
    if (prev >= 0 && nodes_[prev].alive) into_goal = findEdge(prev, goal_);
    // The root on the last inner layer belongs to its chain too.
    if (into_goal < 0) continue;
    edges_[into_goal].alive = false;
    out.removed_edges.push_back(into_goal);
    const int n = static_cast<int>(nodes_.size());
    nodes_.push_back({inner, c, true, {}, {}});
    chain_nodes_[static_cast<std::size_t>(c) * inner + (inner - 1)] = n;
    out.nodes.push_back(n);
    out.edges.push_back(addEdge(prev, n, false));
    out.edges.push_back(addEdge(n, goal_, false));
    last[static_cast<std::size_t>(c)] = prev;
  }
  // Across: where the rule puts cross edges at layer N - 1 and the two chains were joined from
  // layer N - 2 to N - 1 (so lateral neighbours, also for grown chains).
  if (crossLayer(inner_old)) {
    for (int a = 0; a < chains_; ++a) {
      const int from = last[static_cast<std::size_t>(a)];
      if (from < 0) continue;
      for (int b = 0; b < chains_; ++b) {
        if (b == a || last[static_cast<std::size_t>(b)] < 0) continue;
        const int before = inner_old - 1 >= 1 ? chainNode(a, inner_old - 1) : -1;
        const bool joined = before >= 0 && findEdge(before, last[static_cast<std::size_t>(b)]) >= 0;
        if (!joined) continue;
        out.edges.push_back(addEdge(from, chainNode(b, inner), true));
      }
    }
  }
  return out;
}

std::vector<char> ChainGraph::reachableMask(int without) const {
  std::vector<char> seen(nodes_.size(), 0);
  std::vector<int> stack{root_};
  seen[root_] = 1;
  while (!stack.empty()) {
    const int n = stack.back();
    stack.pop_back();
    for (int e : nodes_[n].out_edges) {
      const GraphEdge& edge = edges_[e];
      const GraphNode& to = nodes_[edge.to];
      if (!edge.alive || !to.alive || seen[edge.to]) continue;
      if (without >= 0 && to.chain == without && edge.to != root_) continue;
      seen[edge.to] = 1;
      stack.push_back(edge.to);
    }
  }
  return seen;
}

bool ChainGraph::chainRemovable(int chain) const {
  if (chain < 0 || chain >= chains_) return false;
  const std::vector<char> seen = reachableMask(chain);
  for (std::size_t n = 0; n < nodes_.size(); ++n) {
    if (nodes_[n].alive && nodes_[n].chain != chain && !seen[n]) return false;
  }
  return true;
}

ChainGraph::Removed ChainGraph::removeChain(int chain) {
  if (chain < 0 || chain >= chains_) {
    throw std::invalid_argument("ChainGraph::removeChain: " + std::to_string(chain) +
                                " is not a chain");
  }
  return removeAllBut(reachableMask(chain), nullptr);
}

void ChainGraph::aliveChainNodes(int chain, std::vector<int>& out) const {
  out.clear();
  if (chain < 0 || chain >= chains_) return;
  const int root_layer = nodes_[root_].layer;
  if (root_ != goal_ && nodes_[root_].chain == chain) out.push_back(root_);
  for (int j = std::max(1, root_layer + 1); j <= layers_ - 1; ++j) {
    const int n = chainNode(chain, j);
    if (n >= 0 && nodes_[n].alive) out.push_back(n);
  }
}

int ChainGraph::addEdge(int from, int to, bool cross) {
  const int e = static_cast<int>(edges_.size());
  edges_.push_back({from, to, cross, true});
  nodes_[from].out_edges.push_back(e);
  nodes_[to].in_edges.push_back(e);
  return e;
}

int ChainGraph::chainNode(int chain, int layer) const {
  if (chain < 0 || chain >= chains_ || layer < 1 || layer > layers_ - 1) return -1;
  return chain_nodes_[chain * (layers_ - 1) + (layer - 1)];
}

std::size_t ChainGraph::aliveNodeCount() const {
  return static_cast<std::size_t>(
      std::count_if(nodes_.begin(), nodes_.end(), [](const GraphNode& n) { return n.alive; }));
}

std::size_t ChainGraph::aliveEdgeCount() const {
  return static_cast<std::size_t>(
      std::count_if(edges_.begin(), edges_.end(), [](const GraphEdge& e) { return e.alive; }));
}

int ChainGraph::findEdge(int from, int to) const {
  if (from < 0 || from >= static_cast<int>(nodes_.size())) return -1;
  for (int e : nodes_[from].out_edges) {
    if (edges_[e].alive && edges_[e].to == to) return e;
  }
  return -1;
}

std::vector<int> ChainGraph::reachableFrom(int from) const {
  std::vector<int> result;
  if (from < 0 || from >= static_cast<int>(nodes_.size()) || !nodes_[from].alive) return result;
  std::vector<char> seen(nodes_.size(), 0);
  std::vector<int> stack{from};
  seen[from] = 1;
  while (!stack.empty()) {
    const int n = stack.back();
    stack.pop_back();
    result.push_back(n);
    for (int e : nodes_[n].out_edges) {
      const GraphEdge& edge = edges_[e];
      if (edge.alive && nodes_[edge.to].alive && !seen[edge.to]) {
        seen[edge.to] = 1;
        stack.push_back(edge.to);
      }
    }
  }
  return result;
}

ChainGraph::Removed ChainGraph::removeAllBut(const std::vector<char>& keep_node,
                                             const std::vector<char>* keep_edge) {
  Removed removed;
  for (std::size_t e = 0; e < edges_.size(); ++e) {
    GraphEdge& edge = edges_[e];
    if (!edge.alive) continue;
    const bool keep = keep_node[edge.from] && keep_node[edge.to] && (!keep_edge || (*keep_edge)[e]);
    if (!keep) {
      edge.alive = false;
      removed.edges.push_back(static_cast<int>(e));
    }
  }
  for (std::size_t n = 0; n < nodes_.size(); ++n) {
    if (nodes_[n].alive && !keep_node[n]) {
      nodes_[n].alive = false;
      removed.nodes.push_back(static_cast<int>(n));
    }
  }
  return removed;
}

ChainGraph::Removed ChainGraph::advanceRoot(int new_root) {
  if (findEdge(root_, new_root) < 0 || !nodes_[new_root].alive) {
    throw std::invalid_argument("ChainGraph::advanceRoot: node " + std::to_string(new_root) +
                                " is not an alive successor of the root");
  }
  std::vector<char> keep(nodes_.size(), 0);
  for (int n : reachableFrom(new_root)) keep[n] = 1;
  root_ = new_root;
  return removeAllBut(keep, nullptr);
}

ChainGraph::Removed ChainGraph::collapseTo(const std::vector<int>& path) {
  if (path.size() < 2 || path.front() != root_ || path.back() != goal_) {
    throw std::invalid_argument("ChainGraph::collapseTo: the path must run from root to goal");
  }
  std::vector<char> keep_node(nodes_.size(), 0), keep_edge(edges_.size(), 0);
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const int e = findEdge(path[i], path[i + 1]);
    if (e < 0) throw std::invalid_argument("ChainGraph::collapseTo: nodes not joined by an edge");
    keep_edge[e] = 1;
  }
  for (int n : path) keep_node[n] = 1;
  return removeAllBut(keep_node, &keep_edge);
}

GraphPath bestPath(const ChainGraph& graph, const std::vector<double>& edge_cost,
                   const std::vector<char>& edge_feasible,
                   const std::vector<char>* edge_clear_of_static) {
  const auto& nodes = graph.nodes();
  const auto& edges = graph.edges();
  const double inf = std::numeric_limits<double>::infinity();
  // Nodes in layer order: every alive edge goes from layer j to j + 1, so relaxing the edges of
  // the nodes in increasing layer order visits each edge after its source is final.
  std::vector<int> order;
  order.reserve(nodes.size());
  for (std::size_t n = 0; n < nodes.size(); ++n) {
    if (nodes[n].alive) order.push_back(static_cast<int>(n));
  }
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return nodes[a].layer < nodes[b].layer; });

  std::vector<double> dist(nodes.size());
  std::vector<int> via(nodes.size());
  // Passes from the strictest admission to none: feasible edges, edges clear of static
  // obstacles, every alive edge.
  enum class Admit { Feasible, ClearOfStatic, Any };
  for (const Admit admit : {Admit::Feasible, Admit::ClearOfStatic, Admit::Any}) {
    if (admit == Admit::ClearOfStatic && !edge_clear_of_static) continue;
    std::fill(dist.begin(), dist.end(), inf);
    std::fill(via.begin(), via.end(), -1);
    dist[graph.root()] = 0.0;
    for (int n : order) {
      if (dist[n] == inf) continue;
      for (int e : nodes[n].out_edges) {
        const GraphEdge& edge = edges[e];
        if (!edge.alive || !nodes[edge.to].alive) continue;
        if (admit == Admit::Feasible && !edge_feasible[e]) continue;
        if (admit == Admit::ClearOfStatic && !(*edge_clear_of_static)[e]) continue;
        const double d = dist[n] + edge_cost[e];
        if (d < dist[edge.to]) {
          dist[edge.to] = d;
          via[edge.to] = e;
        }
      }
    }
    if (dist[graph.goal()] == inf) continue;
    GraphPath path;
    path.cost = dist[graph.goal()];
    path.feasible = admit == Admit::Feasible;
    path.clear_of_static = admit != Admit::Any;
    for (int n = graph.goal(); n != graph.root(); n = edges[via[n]].from) {
      path.nodes.push_back(n);
      path.edges.push_back(via[n]);
    }
    path.nodes.push_back(graph.root());
    std::reverse(path.nodes.begin(), path.nodes.end());
    std::reverse(path.edges.begin(), path.edges.end());
    return path;
  }
  return {};
}

}  // namespace posh::graph
