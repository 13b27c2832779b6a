// Class keeping (graph::ClassKeeper, ChainGraph::addChain / removeChain): the classes of the
// chains' root-to-goal paths, and a chain grown back in the class that pruning lost, on a
// hand-made scene with one disc between start and goal.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>

#include "posh/graph/ClassKeeper.h"
#include "posh/graph/SpaceTimeSeeder.h"
#include "posh/graph/TrajectoryGraph.h"

using posh::graph::ChainGraph;
using posh::graph::ClassKeeper;
using posh::graph::GraphEdge;
using posh::graph::TrajectoryGraph;
using posh::graph::TrajectoryGraphSettings;
using posh::homotopy::toString;
using posh::homotopy::Word;

namespace {

// One disc of radius 1 centred at (0, 5), between the start (0.1, 0) and the goal (0.1, 10).
// The ray goes up from (0, 5): a path around the disc on the left crosses it once (t0) on its
// way back to the goal, one on the right never ("e").
class Disc final : public posh::distance::DistanceSource {
 public:
  explicit Disc(bool with_discs = true) : with_discs_(with_discs) {}
  void distances(const Eigen::Vector3d& p, double cutoff, double t,
                 std::vector<posh::distance::ObstacleDistance>& out) const override {
    out.clear();
    posh::distance::ObstacleDistance d;
    if (minDistance(p, t, &d) < cutoff) out.push_back(d);
  }
  double minDistance(const Eigen::Vector3d& p, double,
                     posh::distance::ObstacleDistance* nearest) const override {
    Eigen::Vector3d q = p - kCentre;
    q.z() = 0;
    const double r = q.norm();
    if (nearest) {
      nearest->obstacle = 0;
      nearest->distance = r - 1.0;
      nearest->gradient = r > 1e-12 ? Eigen::Vector3d(q / r) : Eigen::Vector3d::UnitX();
    }
    return r - 1.0;
  }
  bool obstacleDiscs(double, std::vector<posh::distance::ObstacleDisc>& out) const override {
    out.clear();
    if (!with_discs_) return false;
    out.push_back({kCentre, 1.0});
    return true;
  }
  int dimension() const override { return 2; }

 private:
  inline static const Eigen::Vector3d kCentre{0.0, 5.0, 0.0};
  bool with_discs_;
};

TrajectoryGraphSettings settings(int chains, bool keep) {
  TrajectoryGraphSettings s;
  s.chains = chains;
  s.interconnect_ratio = 1.0;
  s.support_states = 10;
  s.dt = 1.0;
  s.robot_radius = 0.2;
  s.keep_classes = keep;
  s.regrow_period = 1;
  s.switch_margin = 0.0;  // class keeping alone (the hysteresis keeps its path's chains)
  return s;
}

const Eigen::Vector4d kStart(0.1, 0.0, 0.0, 0.0);
const Eigen::Vector2d kGoal(0.1, 10.0);

// A seed around the disc at lateral position x (negative: left of it).
std::vector<Eigen::VectorXd> around(double x) {
  return {Eigen::Vector2d(0.1, 0.0), Eigen::Vector2d(x, 5.0), Eigen::Vector2d(0.1, 10.0)};
}

const std::vector<Eigen::Vector2d> kCentres{{0.0, 5.0}};

// Words of the alive chains, as text, with their chains.
std::vector<std::string> words(const TrajectoryGraph& g, std::vector<int>* chains = nullptr) {
  std::vector<Word> w;
  std::vector<int> c;
  ClassKeeper::chainSignatures(g, kCentres, w, c);
  std::vector<std::string> out;
  for (const auto& x : w) out.push_back(toString(x));
  if (chains) *chains = c;
  return out;
}

// Builds both chains on the left of the disc, finds the best path and commits one step.
void buildLeftAndCommit(TrajectoryGraph& g) {
  const std::vector<std::vector<Eigen::VectorXd>> seeds{around(-2.5), around(-3.5)};
  ASSERT_TRUE(g.build(kStart, kGoal, 0.0, &seeds));
  ASSERT_FALSE(g.updateBestPath().nodes.empty());
  g.commit(g.state(g.best().nodes[1]), 1.0);
}

}  // namespace

TEST(ClassKeeper, ChainsOnEitherSideOfADiscAreTwoClasses) {
  Disc disc;
  TrajectoryGraph g(settings(2, false), 2, &disc);
  const std::vector<std::vector<Eigen::VectorXd>> seeds{around(-2.5), around(2.7)};
  ASSERT_TRUE(g.build(kStart, kGoal, 0.0, &seeds));
  EXPECT_EQ(words(g), (std::vector<std::string>{"t0", "e"}));
  ClassKeeper keeper;
  EXPECT_EQ(keeper.update(g, true).classes, 2);
  EXPECT_EQ(keeper.stats().surviving, 2);
  EXPECT_FALSE(keeper.stats().attempted);  // nothing missing
  // Both on the same side: one class.
  const std::vector<std::vector<Eigen::VectorXd>> left{around(-2.5), around(-3.5)};
  ASSERT_TRUE(g.build(kStart, kGoal, 0.0, &left));
  keeper.reset();
  EXPECT_EQ(keeper.update(g, true).classes, 1);
}

TEST(ClassKeeper, WithoutObstacleDiscsNothingIsCounted) {
  Disc disc(false);
  TrajectoryGraph g(settings(2, true), 2, &disc);
  ASSERT_TRUE(g.build(kStart, kGoal, 0.0));
  ClassKeeper keeper;
  EXPECT_EQ(keeper.update(g, true).classes, -1);
  EXPECT_EQ(keeper.stats().grown, 0);
}

TEST(ClassKeeper, GrowsTheMissingSideBackAfterPruning) {
  Disc disc;
  TrajectoryGraph g(settings(2, true), 2, &disc);
  buildLeftAndCommit(g);
  ASSERT_EQ(words(g), (std::vector<std::string>{"t0", "t0"}));
  ClassKeeper keeper;
  const auto& stats = keeper.update(g, true);
  EXPECT_TRUE(stats.attempted);
  EXPECT_EQ(stats.surviving, 1);
  EXPECT_EQ(stats.grown, 1);
  EXPECT_EQ(stats.classes, 2);
  EXPECT_GE(stats.available, 2);
  // The cap of N_I chains: the chain that repeated the root's class made room for the new one.
  std::vector<int> chains;
  const auto w = words(g, &chains);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(chains.back(), 2);  // the grown chain
  EXPECT_EQ(w.back(), "e");
  EXPECT_NE(w.front(), w.back());
  // Its nodes start at the layer after the root, on the right of the disc, and it has the
  // factors of the originals: after a warm solve it is still on the right and collision-free.
  const ChainGraph& topo = g.topology();
  std::vector<int> nodes;
  topo.aliveChainNodes(2, nodes);
  ASSERT_EQ(nodes.size(), 8u);  // layers 2..9
  EXPECT_EQ(topo.node(nodes.front()).layer, g.rootLayer() + 1);
  EXPECT_GE(topo.findEdge(topo.root(), nodes.front()), 0);
  EXPECT_GE(topo.findEdge(nodes.back(), topo.goal()), 0);
  const auto summary = g.optimize();
  EXPECT_GT(summary.iterations, 0);
  EXPECT_EQ(words(g), w);
  for (int n : nodes) {
    const Eigen::Vector3d p(g.state(n).x(), g.state(n).y(), 0.0);
    EXPECT_GT(disc.minDistance(p, 0.0, nullptr), 0.2) << "node " << n;
  }
  const int middle = nodes[nodes.size() / 2];
  EXPECT_GT(g.state(middle).x(), 1.0);
  EXPECT_FALSE(g.updateBestPath().nodes.empty());
}

TEST(ClassKeeper, GrowsTheMissingSideAlongTheSearchsWay) {
  // The same pruning, with the space-time search as the way finder (bound as GraphPlanner binds
  // it): the grown chain starts on the search's way in the missing class, clear of the disc.
  Disc disc;
  TrajectoryGraphSettings s = settings(2, true);
  s.max_speed = 3.0;
  TrajectoryGraph g(s, 2, &disc);
  buildLeftAndCommit(g);
  posh::graph::SpaceTimeProblem world;
  world.lower = Eigen::Vector3d(-5, -1, 0);
  world.upper = Eigen::Vector3d(5, 11, 0);
  world.robot_radius = s.robot_radius;
  world.max_speed = s.max_speed;
  world.static_obstacles = {1};
  std::vector<std::vector<Eigen::VectorXd>> found;
  int calls = 0;
  ClassKeeper keeper;
  keeper.setWayFinder([&](const std::vector<std::vector<Eigen::VectorXd>>& guides,
                          std::vector<std::vector<Eigen::VectorXd>>& ways) {
    ++calls;
    posh::graph::SeedRequest request;
    request.start = guides.front().front();
    request.goal = guides.front().back();
    request.time = g.time();
    request.max_layers = s.support_states - g.rootLayer();
    request.guides = &guides;
    posh::graph::SeedPlan plan = posh::graph::SpaceTimeSeeder(disc, world).plan(s, request);
    if (!plan.feasible) return false;
    ways = plan.seeds;
    found = plan.seeds;
    return true;
  });
  const auto& stats = keeper.update(g, true);
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(stats.grown, 1);
  EXPECT_EQ(stats.classes, 2);
  std::vector<int> chains;
  const auto w = words(g, &chains);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(w.back(), "e");
  // Its initial nodes are one of the found ways, layer by layer, each clear of the disc.
  std::vector<int> nodes;
  g.topology().aliveChainNodes(chains.back(), nodes);
  ASSERT_FALSE(nodes.empty());
  bool on_a_way = false;
  for (const auto& way : found) {
    if (way.size() != nodes.size() + 2) continue;  // the root, the chain's nodes, the goal
    bool same = true;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      same = same && (g.state(nodes[i]).head<2>() - way[i + 1]).norm() < 1e-12;
    }
    on_a_way = on_a_way || same;
  }
  EXPECT_TRUE(on_a_way);
  for (int n : nodes) {
    const Eigen::Vector3d p(g.state(n).x(), g.state(n).y(), 0.0);
    EXPECT_GE(disc.minDistance(p, 0.0, nullptr), s.robot_radius) << "node " << n;
  }
}

TEST(ClassKeeper, ThePaperModeDoesNotRegrow) {
  Disc disc;
  TrajectoryGraph g(settings(2, false), 2, &disc);
  buildLeftAndCommit(g);
  ClassKeeper keeper;
  EXPECT_EQ(keeper.update(g, true).classes, 1);
  EXPECT_EQ(keeper.stats().grown, 0);
  EXPECT_EQ(g.topology().chains(), 2);
}

TEST(ClassKeeper, WaitsForTheRegrowPeriodUnlessTheCountDrops) {
  Disc disc;
  TrajectoryGraphSettings s = settings(3, true);
  s.regrow_period = 3;
  TrajectoryGraph g(s, 2, &disc);
  // Three chains in one class, after the build update: no drop, so only every third update
  // may attempt.
  const std::vector<std::vector<Eigen::VectorXd>> seeds{around(-2.5), around(-3.0), around(-3.5)};
  ASSERT_TRUE(g.build(kStart, kGoal, 0.0, &seeds));
  ClassKeeper keeper;
  keeper.update(g, false);  // the build: counts only
  EXPECT_EQ(keeper.stats().classes, 1);
  EXPECT_FALSE(keeper.update(g, true).attempted);  // second update
  EXPECT_TRUE(keeper.update(g, true).attempted);   // third: due
  EXPECT_GE(keeper.stats().grown, 1);
}

TEST(ClassKeeper, KeepsTheChainsTheClassHysteresisHolds) {
  // As GrowsTheMissingSideBackAfterPruning, with the hysteresis on: the best path's remainder
  // runs along the chain that repeats the root's class, so that chain stays and the missing
  // side is not grown within the cap of N_I chains.
  Disc disc;
  TrajectoryGraphSettings s = settings(2, true);
  s.switch_margin = 0.1;
  TrajectoryGraph g(s, 2, &disc);
  buildLeftAndCommit(g);
  std::vector<int> chains;
  ASSERT_EQ(words(g, &chains), (std::vector<std::string>{"t0", "t0"}));
  bool held = false;
  for (int c : chains)
    held = held || (g.incumbentUses(c) && c != g.topology().node(g.topology().root()).chain);
  ASSERT_TRUE(held) << "the committed path does not run along the duplicate chain";
  ClassKeeper keeper;
  const auto& stats = keeper.update(g, true);
  EXPECT_TRUE(stats.attempted);
  EXPECT_EQ(stats.grown, 0);
  EXPECT_EQ(words(g), (std::vector<std::string>{"t0", "t0"}));
}

TEST(ChainGraphGrowth, AddChainAppendsNodesEdgesAndCrossEdgesAtTheConstructionLayers) {
  ChainGraph g(3, 8, 1.0);
  const std::size_t nodes_before = g.nodes().size();
  const std::size_t edges_before = g.edges().size();
  g.advanceRoot(g.chainNode(1, 1));
  const int old_node = g.chainNode(0, 4);
  const ChainGraph::Added added = g.addChain({0});
  EXPECT_EQ(added.chain, 3);
  EXPECT_EQ(g.chains(), 4);
  ASSERT_EQ(added.nodes.size(), 6u);  // layers 2..7
  EXPECT_EQ(added.nodes.front(), static_cast<int>(nodes_before));
  EXPECT_EQ(g.chainNode(0, 4), old_node);  // indices stay
  for (std::size_t i = 0; i < added.nodes.size(); ++i) {
    EXPECT_EQ(g.node(added.nodes[i]).layer, static_cast<int>(i) + 2);
    EXPECT_EQ(g.chainNode(3, static_cast<int>(i) + 2), added.nodes[i]);
  }
  // root -> first, 5 along, last -> goal, and with R_I = 1 two cross edges at layers 2..6.
  EXPECT_EQ(added.edges.size(), 7u + 10u);
  EXPECT_EQ(g.edges().size(), edges_before + 17u);
  for (int e : added.edges) {
    EXPECT_EQ(g.node(g.edge(e).to).layer, g.node(g.edge(e).from).layer + 1);
    if (g.edge(e).cross) {
      const int a = g.node(g.edge(e).from).chain, b = g.node(g.edge(e).to).chain;
      EXPECT_TRUE((a == 3 && b == 0) || (a == 0 && b == 3));
    }
  }
  EXPECT_EQ(g.chainNode(3, 1), -1);
  std::vector<int> alive;
  g.aliveChainNodes(3, alive);
  EXPECT_EQ(alive, added.nodes);
  g.aliveChainNodes(1, alive);
  EXPECT_EQ(alive.front(), g.root());  // the root counts as a node of its chain
  // A neighbour that is not a chain.
  EXPECT_THROW(g.addChain({7}), std::invalid_argument);
}

TEST(ChainGraphGrowth, RemoveChainPrunesWhatOnlyItReached) {
  // R_I = 0: chains meet only at the root and the goal, so any chain is removable alone; with
  // cross edges a chain that is the only way to another is not.
  ChainGraph g(3, 6, 0.0);
  g.advanceRoot(g.chainNode(1, 1));
  // Only chain 1 is left (no cross edges).
  EXPECT_EQ(g.aliveNodeCount(), 6u);
  const auto a = g.addChain({});
  const auto b = g.addChain({a.chain});
  EXPECT_TRUE(g.chainRemovable(b.chain));
  EXPECT_TRUE(g.chainRemovable(a.chain));
  const auto removed = g.removeChain(b.chain);
  EXPECT_EQ(removed.nodes.size(), b.nodes.size());
  for (int n : b.nodes) EXPECT_FALSE(g.node(n).alive);
  for (int n : a.nodes) EXPECT_TRUE(g.node(n).alive);

  ChainGraph h(3, 6, 1.0);
  h.advanceRoot(h.chainNode(0, 1));
  // Chain 2 is reached only through chain 1's cross edges (chain 0 has none to it).
  EXPECT_FALSE(h.chainRemovable(1));
  EXPECT_TRUE(h.chainRemovable(2));
  h.removeChain(1);
  for (int j = 2; j <= 5; ++j) EXPECT_FALSE(h.node(h.chainNode(2, j)).alive);
}

TEST(ChainGraphGrowth, ExtendGoalAddsALayerBeforeTheGoal) {
  ChainGraph g(3, 5, 1.0);
  const int old_last = g.chainNode(1, 4);
  const int into_goal = g.findEdge(old_last, g.goal());
  ASSERT_GE(into_goal, 0);
  const ChainGraph::Extended ext = g.extendGoal();
  EXPECT_EQ(g.layers(), 6);
  EXPECT_EQ(g.node(g.goal()).layer, 6);
  ASSERT_EQ(ext.nodes.size(), 3u);
  EXPECT_EQ(ext.removed_edges.size(), 3u);
  EXPECT_FALSE(g.edge(into_goal).alive);
  EXPECT_EQ(g.chainNode(1, 4), old_last);  // earlier layers keep their nodes
  for (int c = 0; c < 3; ++c) {
    const int n = g.chainNode(c, 5);
    ASSERT_GE(n, 0);
    EXPECT_EQ(g.node(n).layer, 5);
    EXPECT_EQ(g.node(n).chain, c);
    EXPECT_GE(g.findEdge(g.chainNode(c, 4), n), 0);
    EXPECT_GE(g.findEdge(n, g.goal()), 0);
  }
  // R_I = 1: cross edges from layer 4 to 5 between the adjacent chains only, both ways.
  int cross = 0;
  for (int e : ext.edges) {
    const GraphEdge& edge = g.edge(e);
    EXPECT_EQ(g.node(edge.to).layer, g.node(edge.from).layer + 1);
    if (!edge.cross) continue;
    ++cross;
    EXPECT_EQ(std::abs(g.node(edge.from).chain - g.node(edge.to).chain), 1);
  }
  EXPECT_EQ(cross, 4);
  EXPECT_EQ(ext.edges.size(), 6u + 4u);
  // Everything stays reachable from the root; after a step it still grows.
  EXPECT_EQ(g.reachableFrom(g.root()).size(), g.aliveNodeCount());
  g.advanceRoot(g.chainNode(0, 1));
  const ChainGraph::Extended more = g.extendGoal();
  EXPECT_EQ(more.nodes.size(), 3u);  // every chain is still reachable from chain 0's node
  EXPECT_EQ(g.reachableFrom(g.root()).size(), g.aliveNodeCount());
  // At the goal there is nothing to extend.
  ChainGraph single(1, 2, 0.0);
  single.advanceRoot(single.chainNode(0, 1));
  single.advanceRoot(single.goal());
  EXPECT_THROW(single.extendGoal(), std::logic_error);
}

TEST(TrajectoryGraphGrowth, ExtendGoalMovesTheGoalOneLayerLaterWithItsFactors) {
  Disc disc;
  TrajectoryGraphSettings s = settings(2, false);
  TrajectoryGraph g(s, 2, &disc);
  const std::vector<std::vector<Eigen::VectorXd>> seeds{around(-2.5), around(2.5)};
  ASSERT_TRUE(g.build(kStart, kGoal, 0.0, &seeds));
  g.optimize();
  ASSERT_TRUE(g.updateBestPath().feasible);
  g.commit(g.state(g.best().nodes[1]), 1.0);
  const std::size_t factors_before = g.problem().numFactors();
  const Eigen::VectorXd old_goal = g.state(g.topology().goal());
  const Eigen::Vector2d new_goal(0.1, 11.0), velocity(0.0, 1.0);
  g.extendGoal(new_goal, velocity);
  EXPECT_EQ(g.settings().support_states, 11);
  EXPECT_EQ(g.topology().node(g.topology().goal()).layer, 11);
  EXPECT_TRUE(g.state(g.topology().goal()).head<2>().isApprox(new_goal));
  EXPECT_TRUE(g.state(g.topology().goal()).tail<2>().isApprox(velocity));
  // The new nodes start where the goal was; each brings its node and edge factors.
  for (int c = 0; c < 2; ++c) {
    const int n = g.topology().chainNode(c, 10);
    ASSERT_GE(n, 0);
    EXPECT_TRUE(g.state(n).isApprox(old_goal));
  }
  EXPECT_GT(g.problem().numFactors(), factors_before);
  // The goal's prior is the new one: the optimum ends there, and the plan is feasible.
  g.optimize();
  const auto& best = g.updateBestPath();
  ASSERT_FALSE(best.nodes.empty());
  EXPECT_TRUE(best.feasible);
  EXPECT_EQ(best.nodes.size(), static_cast<std::size_t>(11 - g.rootLayer() + 1));
  EXPECT_LT((g.state(g.topology().goal()).head<2>() - new_goal).norm(), 0.05);
  EXPECT_THROW(g.extendGoal(Eigen::Vector3d(0, 0, 0), velocity), std::invalid_argument);
}
