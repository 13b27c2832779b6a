// ChainGraph topology, pruning, collapsing, and the optimality of bestPath against brute force.
#include <gtest/gtest.h>

#include <functional>
#include <limits>
#include <random>

#include "posh/graph/ChainGraph.h"

using posh::graph::bestPath;
using posh::graph::ChainGraph;
using posh::graph::GraphPath;

namespace {

int crossEdges(const ChainGraph& g) {
  int n = 0;
  for (const auto& e : g.edges()) n += (e.alive && e.cross) ? 1 : 0;
  return n;
}

// Every root-to-goal path over alive edges, by exhaustive DFS.
void enumeratePaths(const ChainGraph& g, int node, std::vector<int>& edges,
                    const std::function<void(const std::vector<int>&)>& visit) {
  if (node == g.goal()) {
    visit(edges);
    return;
  }
  for (int e : g.node(node).out_edges) {
    const auto& edge = g.edge(e);
    if (!edge.alive || !g.node(edge.to).alive) continue;
    edges.push_back(e);
    enumeratePaths(g, edge.to, edges, visit);
    edges.pop_back();
  }
}

// Brute-force optimum with the same preference as bestPath: feasible paths first.
GraphPath bruteForce(const ChainGraph& g, const std::vector<double>& cost,
                     const std::vector<char>& feasible) {
  GraphPath best;
  best.cost = std::numeric_limits<double>::infinity();
  std::vector<int> edges;
  enumeratePaths(g, g.root(), edges, [&](const std::vector<int>& path) {
    double c = 0;
    bool ok = true;
    for (int e : path) {
      c += cost[e];
      ok = ok && feasible[e];
    }
    const bool better = (ok && !best.feasible) || (ok == best.feasible && c < best.cost);
    if (better) {
      best.cost = c;
      best.feasible = ok;
      best.edges = path;
    }
  });
  return best;
}

}  // namespace

TEST(ChainGraph, ConstructionCountsNodesAndEdges) {
  const ChainGraph g(4, 10, 1.0);
  EXPECT_EQ(g.aliveNodeCount(), 2u + 4u * 9u);
  EXPECT_EQ(g.node(g.root()).layer, 0);
  EXPECT_EQ(g.node(g.goal()).layer, 10);
  // Along chains: N edges per chain. Across: 2 per adjacent pair at layers 1..N-2.
  EXPECT_EQ(crossEdges(g), 2 * 3 * 8);
  EXPECT_EQ(g.aliveEdgeCount(), 4u * 10u + 48u);
  EXPECT_EQ(crossEdges(ChainGraph(4, 10, 0.0)), 0);
  EXPECT_EQ(crossEdges(ChainGraph(4, 10, 0.5)), 2 * 3 * 4);  // layers 2, 4, 6, 8
  EXPECT_EQ(crossEdges(ChainGraph(1, 10, 1.0)), 0);
  for (const auto& e : g.edges()) EXPECT_EQ(g.node(e.to).layer, g.node(e.from).layer + 1);
  // Cross edges join adjacent chains only.
  for (const auto& e : g.edges()) {
    if (e.cross) {
      EXPECT_EQ(std::abs(g.node(e.from).chain - g.node(e.to).chain), 1);
    }
  }
}

TEST(ChainGraph, RejectsBadArguments) {
  EXPECT_THROW(ChainGraph(0, 10, 0.5), std::invalid_argument);
  EXPECT_THROW(ChainGraph(2, 1, 0.5), std::invalid_argument);
  EXPECT_THROW(ChainGraph(2, 10, 1.5), std::invalid_argument);
  EXPECT_THROW(ChainGraph(2, 10, std::nan("")), std::invalid_argument);
  ChainGraph g(2, 5, 1.0);
  EXPECT_THROW(g.advanceRoot(g.goal()), std::invalid_argument);  // not a successor
}

TEST(ChainGraph, AdvanceRootPrunesExactlyTheUnreachableNodes) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    ChainGraph g(1 + static_cast<int>(rng() % 5), 3 + static_cast<int>(rng() % 8),
                 (rng() % 5) / 4.0);
    while (g.root() != g.goal()) {
      std::vector<int> successors;
      for (int e : g.node(g.root()).out_edges) {
        if (g.edge(e).alive) successors.push_back(g.edge(e).to);
      }
      ASSERT_FALSE(successors.empty());
      const int next = successors[rng() % successors.size()];
      const int old_root = g.root();
      const int layer = g.node(next).layer;
      const auto reachable = g.reachableFrom(next);
      const auto removed = g.advanceRoot(next);
      EXPECT_EQ(g.root(), next);
      EXPECT_FALSE(g.node(old_root).alive);
      EXPECT_EQ(g.aliveNodeCount(), reachable.size());
      for (int n : removed.nodes) EXPECT_FALSE(g.node(n).alive);
      for (std::size_t n = 0; n < g.nodes().size(); ++n) {
        if (g.node(n).alive) {
          EXPECT_GE(g.node(n).layer, layer);
        }
      }
      // Every alive edge joins alive nodes; the goal stays reachable.
      for (const auto& e : g.edges()) {
        if (e.alive) {
          EXPECT_TRUE(g.node(e.from).alive && g.node(e.to).alive);
        }
      }
      EXPECT_TRUE(g.node(g.goal()).alive);
    }
  }
}

TEST(ChainGraph, BestPathIsOptimalAgainstBruteForce) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> cost(0.0, 10.0);
  int infeasible_cases = 0;
  for (int trial = 0; trial < 300; ++trial) {
    ChainGraph g(1 + static_cast<int>(rng() % 4), 2 + static_cast<int>(rng() % 6),
                 (rng() % 5) / 4.0);
    // Random pruning steps first, so the search also runs on pruned graphs.
    for (int s = static_cast<int>(rng() % 3); s > 0 && g.root() != g.goal(); --s) {
      for (int e : g.node(g.root()).out_edges) {
        if (g.edge(e).alive) {
          g.advanceRoot(g.edge(e).to);
          break;
        }
      }
    }
    if (g.root() == g.goal()) continue;
    std::vector<double> c(g.edges().size());
    std::vector<char> f(g.edges().size());
    const double p_infeasible = (rng() % 3) * 0.3;
    for (std::size_t e = 0; e < c.size(); ++e) {
      c[e] = cost(rng);
      f[e] = std::uniform_real_distribution<double>(0, 1)(rng) >= p_infeasible;
    }
    const GraphPath expected = bruteForce(g, c, f);
    const GraphPath got = bestPath(g, c, f);
    ASSERT_FALSE(got.nodes.empty());
    EXPECT_EQ(got.feasible, expected.feasible);
    EXPECT_NEAR(got.cost, expected.cost, 1e-9);
    infeasible_cases += got.feasible ? 0 : 1;
    // The returned path is consistent: root to goal along alive edges, costs add up.
    ASSERT_EQ(got.edges.size() + 1, got.nodes.size());
    EXPECT_EQ(got.nodes.front(), g.root());
    EXPECT_EQ(got.nodes.back(), g.goal());
    double sum = 0;
    for (std::size_t i = 0; i < got.edges.size(); ++i) {
      EXPECT_EQ(g.findEdge(got.nodes[i], got.nodes[i + 1]), got.edges[i]);
      sum += c[got.edges[i]];
    }
    EXPECT_NEAR(sum, got.cost, 1e-9);
  }
  EXPECT_GT(infeasible_cases, 0);  // the fallback branch was exercised
}

// Three admissions, strictest first: every edge feasible; every edge clear of static obstacles
// (feasible implies clear, as TrajectoryGraph marks them); any. Brute force ranks every path by
// its admission, then by cost.
TEST(ChainGraph, BestPathPrefersPathsClearOfStaticObstaclesAgainstBruteForce) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> cost(0.0, 10.0), u(0.0, 1.0);
  int clear_cases = 0, any_cases = 0;
  for (int trial = 0; trial < 300; ++trial) {
    ChainGraph g(1 + static_cast<int>(rng() % 4), 2 + static_cast<int>(rng() % 6),
                 (rng() % 5) / 4.0);
    std::vector<double> c(g.edges().size());
    std::vector<char> f(g.edges().size()), clear(g.edges().size());
    for (std::size_t e = 0; e < c.size(); ++e) {
      c[e] = cost(rng);
      f[e] = u(rng) >= 0.5;
      clear[e] = f[e] || u(rng) >= 0.3;
    }
    GraphPath expected;
    int expected_grade = -1;
    expected.cost = std::numeric_limits<double>::infinity();
    std::vector<int> edges;
    enumeratePaths(g, g.root(), edges, [&](const std::vector<int>& path) {
      double sum = 0;
      bool all_feasible = true, all_clear = true;
      for (int e : path) {
        sum += c[e];
        all_feasible = all_feasible && f[e];
        all_clear = all_clear && clear[e];
      }
      const int grade = all_feasible ? 2 : all_clear ? 1 : 0;
      if (grade > expected_grade || (grade == expected_grade && sum < expected.cost)) {
        expected_grade = grade;
        expected.cost = sum;
      }
    });
    const GraphPath got = bestPath(g, c, f, &clear);
    ASSERT_FALSE(got.nodes.empty());
    EXPECT_EQ(got.feasible, expected_grade == 2);
    EXPECT_EQ(got.clear_of_static, expected_grade >= 1);
    EXPECT_NEAR(got.cost, expected.cost, 1e-9);
    clear_cases += expected_grade == 1 ? 1 : 0;
    any_cases += expected_grade == 0 ? 1 : 0;
    // Without the second vector, the two-admission search of before.
    const GraphPath plain = bestPath(g, c, f);
    EXPECT_EQ(plain.feasible, expected_grade == 2);
    EXPECT_NEAR(plain.cost, bruteForce(g, c, f).cost, 1e-9);
  }
  EXPECT_GT(clear_cases, 0);  // both fallbacks were exercised
  EXPECT_GT(any_cases, 0);
}

TEST(ChainGraph, CollapseKeepsOnlyThePath) {
  ChainGraph g(3, 6, 1.0);
  std::vector<double> c(g.edges().size(), 1.0);
  std::vector<char> f(g.edges().size(), 1);
  for (std::size_t e = 0; e < c.size(); ++e) c[e] = g.edge(e).cross ? 0.1 : 1.0;
  const GraphPath p = bestPath(g, c, f);
  g.collapseTo(p.nodes);
  EXPECT_EQ(g.aliveNodeCount(), p.nodes.size());
  EXPECT_EQ(g.aliveEdgeCount(), p.edges.size());
  EXPECT_NEAR(bestPath(g, c, f).cost, p.cost, 1e-12);
  EXPECT_THROW(g.collapseTo({g.root(), g.goal()}), std::invalid_argument);
}
