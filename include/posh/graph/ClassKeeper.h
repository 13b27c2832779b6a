#pragma once
/// @file
/// Online class keeping for POSH (docs/design.md §4; the POSH paper's future work). Every
/// committed step prunes what the new root cannot reach, so over an episode the graph thins out
/// to one chain and POSH loses what distinguishes it from GPMP2: an alternative route when an
/// obstacle blocks the current one. After each commit the ClassKeeper
///  1. computes the homotopy class of every alive chain's own root-to-goal path (the graph path
///     from the root to the chain's first alive node, then along the chain to the goal) as the
///     reduced h-signature word against rays cast up from the obstacle centres at the current
///     time (posh/homotopy/HSignature.h), and counts the distinct words;
///  2. when fewer than N_I remain and an attempt is due (the count dropped since the last update,
///     or regrow_period steps passed since the last attempt), grows chains from the root
///     towards the goal in missing classes: candidate initial paths are half-ellipses of several
///     widths over the remaining distance and, for the obstacles nearest each kept class, a
///     path around the obstacle on its other side; candidates whose signature is new are taken
///     in order of length plus penetration, and grown with TrajectoryGraph::addChain (cross
///     edges to their lateral neighbours). The step's warm solve then optimises them with the
///     rest of the graph.
/// At most 2 N_I chains are alive after a regrowth, so the cost of a solve stays bounded.
/// 2D only: in 3D (and with a distance source that knows no obstacle discs) nothing is computed
/// and the class count is -1.
///
/// The cost of an update without regrowth is a signature per chain (segments x obstacles, no
/// distance queries); a regrowth adds one distance query per candidate point and changes the
/// solver's structure once. Not thread-safe, like the graph.

#include <Eigen/Core>
#include <functional>
#include <utility>
#include <vector>

#include "posh/distance/DistanceSource.h"
#include "posh/graph/TrajectoryGraph.h"
#include "posh/homotopy/HSignature.h"

namespace posh::graph {

/// What one ClassKeeper::update() found and did.
struct ClassStats {
  /// Distinct classes among the alive chains after any regrowth; -1 when not computed (3D, a
  /// distance source without obstacle discs, the root at the goal).
  int classes = -1;
  int surviving = -1;  ///< the same before the regrowth
  /// Classes the graph could have had this step: `surviving` plus the new classes the
  /// regrowth found room for (the distinct new signatures among its candidates, within the
  /// chain cap); equal to `surviving` when no attempt was made.
  int available = -1;
  int grown = 0;           ///< chains grown by this update (and a rescue after it)
  bool attempted = false;  ///< a regrowth was attempted
  bool rescued = false;    ///< rescue() grew a chain after this update
};

class ClassKeeper {
 public:
  /// For each guide (one position per layer from the root to the goal), the way nearest it that
  /// a space-time search against the graph's prediction finds (the same count and sizes); false
  /// when the prediction admits none (GraphPlanner binds it to graph::SpaceTimeSeeder).
  using WayFinder = std::function<bool(const std::vector<std::vector<Eigen::VectorXd>>& guides,
                                       std::vector<std::vector<Eigen::VectorXd>>& ways)>;
  /// With a way finder, each regrowth candidate is replaced by the way nearest it when that way
  /// is in the candidate's class (an empty function: the candidates as they are).
  void setWayFinder(WayFinder finder) { way_finder_ = std::move(finder); }

  /// Forgets the history (call for a new graph).
  void reset();

  /// Counts the graph's classes and, when `regrow` is true, the graph's keep_classes setting
  /// is on and an attempt is due, grows chains in missing classes. Call after build() or
  /// commit(), before the step's optimize().
  const ClassStats& update(TrajectoryGraph& graph, bool regrow);

  /// The best path collides under the prediction, and a space-time search against the same
  /// prediction found `layer_positions` (one per layer from the root to the goal, as
  /// TrajectoryGraph::addChain takes them): grows them as a chain without cross edges (a
  /// neighbour's priors would pull it back into the collision). When N_I chains are alive, the
  /// one with the most infeasible edges makes room first (never the root's chain, one others
  /// are reached through, nor the class hysteresis's incumbent). Returns the new chain.
  int rescue(TrajectoryGraph& graph, const std::vector<Eigen::VectorXd>& layer_positions);

  /// The result of the last update() (and rescue()).
  const ClassStats& stats() const { return stats_; }

  /// The obstacle centres (x, y) of the last update().
  const std::vector<Eigen::Vector2d>& centres() const { return centres_; }

  /// Reduced signature of each alive chain's own root-to-goal path against `centres`, with the
  /// chain indices (2D graphs). Exposed for tests and pictures.
  static void chainSignatures(const TrajectoryGraph& graph,
                              const std::vector<Eigen::Vector2d>& centres,
                              std::vector<homotopy::Word>& words, std::vector<int>& chains);

 private:
  struct Candidate {
    std::vector<Eigen::Vector2d> points;  // one per layer from the root to the goal
    homotopy::Word word;
    double score = 0.0;   // length + penetration penalty [m]
    double offset = 0.0;  // mean lateral offset from the root-goal axis [m]
  };
  void regrow(TrajectoryGraph& graph, const std::vector<homotopy::Word>& words,
              const std::vector<int>& chains);

  ClassStats stats_;
  int last_classes_ = -1;        // classes after the previous update
  int steps_since_attempt_ = 0;  // updates since the last regrowth attempt
  std::vector<distance::ObstacleDisc> discs_;
  std::vector<Eigen::Vector2d> centres_;
  std::vector<Eigen::Vector2d> way_points_;  // scratch of regrow()
  std::vector<homotopy::Word> words_;
  std::vector<int> chains_;
  WayFinder way_finder_;
};

}  // namespace posh::graph
