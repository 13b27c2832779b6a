#pragma once
/// @file
/// The topology of a GPMP-GRAPH / POSH trajectory graph (docs/design.md §4), without any values or
/// factors: a root (layer 0) and a goal (layer N) shared by N_I chains of support states at
/// layers 1..N-1, edges pointing forward one layer, along chains and across adjacent chains.
/// Supports the online operations: re-rooting + pruning what is unreachable, and collapsing to
/// one path (GPMP-GRAPH after its first solve).
///
/// Node and edge indices are stable for the graph's lifetime (removed ones are flagged dead), so
/// they can serve as solver keys. Not thread-safe.

#include <cstddef>
#include <vector>

namespace posh::graph {

struct GraphNode {
  int layer = 0;   ///< 0 = root at construction; the goal is at layer N
  int chain = -1;  ///< chain index, -1 for the shared root and goal
  bool alive = true;
  std::vector<int> out_edges;  ///< indices of edges leaving this node (alive or not)
  std::vector<int> in_edges;
};

struct GraphEdge {
  int from = -1;
  int to = -1;
  bool cross = false;  ///< between two chains (interconnection), else along a chain
  bool alive = true;
};

class ChainGraph {
 public:
  /// @param chains N_I >= 1. @param layers N >= 2 (so each chain has N - 1 >= 1 nodes).
  /// @param interconnect_ratio R_I in [0, 1]: the fraction of layers j at which adjacent chains
  ///        c and c+1 get the cross edges (c, j) -> (c+1, j+1) and (c+1, j) -> (c, j+1).
  /// @throws std::invalid_argument for out-of-range arguments.
  ChainGraph(int chains, int layers, double interconnect_ratio);

  int chains() const { return chains_; }
  int layers() const { return layers_; }  ///< N (extendGoal() adds one)
  int root() const { return root_; }
  int goal() const { return goal_; }
  const std::vector<GraphNode>& nodes() const { return nodes_; }
  const std::vector<GraphEdge>& edges() const { return edges_; }
  const GraphNode& node(int i) const { return nodes_[i]; }
  const GraphEdge& edge(int i) const { return edges_[i]; }
  /// Node of chain c at layer j (1 <= j <= N-1), or -1.
  int chainNode(int chain, int layer) const;
  std::size_t aliveNodeCount() const;
  std::size_t aliveEdgeCount() const;

  /// Alive nodes reachable from `from` along alive forward edges (including `from`), by DFS.
  std::vector<int> reachableFrom(int from) const;

  /// What an operation removed (indices of nodes and edges now dead).
  struct Removed {
    std::vector<int> nodes;
    std::vector<int> edges;
  };

  /// Online step: `new_root` (a successor of the root) becomes the root; every node not
  /// reachable forward from it, the old root included, is removed with its edges.
  /// @throws std::invalid_argument if new_root is not an alive successor of the root.
  Removed advanceRoot(int new_root);

  /// Keeps only the nodes and edges of `path` (root ... goal, consecutive nodes joined by an
  /// alive edge); everything else is removed. @throws std::invalid_argument for a bad path.
  Removed collapseTo(const std::vector<int>& path);

  /// Index of the alive edge from -> to, or -1.
  int findEdge(int from, int to) const;

  /// What addChain() appended.
  struct Added {
    int chain = -1;
    std::vector<int> nodes;  ///< in layer order
    std::vector<int> edges;
  };

  /// Online class keeping (docs/design.md §4): grows a new chain from the root to the goal, with
  /// nodes at layers root layer + 1 .. N - 1, the edges root -> first node, along the chain and
  /// last node -> goal, and cross edges to each chain in `neighbours` at the layers the
  /// construction's interconnect rule selects (the same absolute layers), in both directions
  /// wherever the neighbour's node is alive. Node and edge indices are appended, so existing
  /// ones stay valid; chains() grows by one.
  /// @throws std::invalid_argument if no chain node fits between the root and the goal or a
  /// neighbour is not a chain index.
  Added addChain(const std::vector<int>& neighbours);

  /// What extendGoal() appended and removed.
  struct Extended {
    std::vector<int> nodes;          ///< the new layer's chain nodes (layer N - 1 after the call)
    std::vector<int> edges;          ///< new edges: into and out of them
    std::vector<int> removed_edges;  ///< the edges that led into the goal before
  };

  /// Receding horizon (docs/design.md §4.2): the graph grows at its far end by one layer. The
  /// goal moves from layer N to N + 1; every chain whose node at layer N - 1 leads into the
  /// goal gets a node at layer N between them (that edge is removed), with cross edges from
  /// layer N - 1 to N where the construction's interconnect rule has them and the two chains
  /// were joined at the layer before. layers() grows by one.
  /// @throws std::logic_error when the root is the goal.
  Extended extendGoal();

  /// Whether every alive node outside `chain` stays reachable from the root without the
  /// chain's nodes (so removeChain(chain) would remove that chain only).
  bool chainRemovable(int chain) const;

  /// Removes the nodes of `chain` (the root excepted) and everything no longer reachable from
  /// the root. @throws std::invalid_argument if chain is not a chain index.
  Removed removeChain(int chain);

  /// Alive nodes of chain c in layer order (empty when the chain is gone). The root counts as
  /// a node of the chain it was on.
  void aliveChainNodes(int chain, std::vector<int>& out) const;

 private:
  Removed removeAllBut(const std::vector<char>& keep_node, const std::vector<char>* keep_edge);
  // Alive nodes reachable from the root without passing through chain `without` (-1: none).
  std::vector<char> reachableMask(int without) const;
  int addEdge(int from, int to, bool cross);

  // Whether the construction puts cross edges (c, j) -> (c', j + 1) at layer j.
  bool crossLayer(int j) const;

  int chains_;
  int layers_;
  double interconnect_ratio_;
  int root_ = 0;
  int goal_ = 0;
  std::vector<GraphNode> nodes_;
  std::vector<GraphEdge> edges_;
  std::vector<int> chain_nodes_;  // chain * (N - 1) + (layer - 1) -> node
};

/// A path through the graph and what it costs.
struct GraphPath {
  std::vector<int> nodes;  ///< root ... goal; empty when the goal is unreachable
  std::vector<int> edges;  ///< nodes.size() - 1 edges
  double cost = 0.0;
  bool feasible = false;  ///< every edge on it is feasible
  /// No edge on it meets a static obstacle or leaves the workspace (true when feasible): what
  /// collisions it has, if any, are predictions, which can be wrong, not walls, which cannot.
  bool clear_of_static = false;
};

/// Optimal path from the root to the goal of a layered DAG by dynamic programming in layer order
/// (every edge goes from layer j to j+1, so this is exact: docs/design.md §4 allows it in place of
/// A*). Paths made only of feasible edges are preferred; if none reaches the goal, the cheapest
/// path over the edges clear of static obstacles (when `edge_clear_of_static` is given), and
/// failing that over all alive edges, is returned with feasible = false. A GP chain pushed
/// through a thin wall costs no more than one that meets a moving obstacle's prediction, but
/// only the second can turn out free (passage family seed 10: the robot followed the first into
/// a dead end).
/// @param edge_cost cost of each edge (by edge index; dead edges ignored), finite.
/// @param edge_feasible feasibility of each edge, same indexing.
/// @param edge_clear_of_static per edge, nonzero when it meets no static obstacle and stays in
///        the workspace (implied by feasible); null: no edge is known to be.
GraphPath bestPath(const ChainGraph& graph, const std::vector<double>& edge_cost,
                   const std::vector<char>& edge_feasible,
                   const std::vector<char>* edge_clear_of_static = nullptr);

}  // namespace posh::graph
