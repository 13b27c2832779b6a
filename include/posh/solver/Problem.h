#pragma once
/// @file
/// A sparse nonlinear least-squares problem: variable blocks plus the factors that couple them.

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "posh/solver/Factor.h"
#include "posh/solver/NormalEquations.h"
#include "posh/solver/Types.h"
#include "posh/solver/Values.h"

namespace posh::solver {

/// Owns the structure of a least-squares problem, minimise sum_k 0.5 * ||e_k(x)||^2 over the
/// variable blocks x. Every variable has the same block size (e.g. a GP support state, 2D = 4
/// or 6). Variables and factors may be added and removed at any time; each such change bumps
/// structureVersion(), and the cached normal-equation pattern (normalEquations()) is rebuilt
/// lazily the next time it is needed — changing only values never rebuilds it.
///
/// Ownership: factors are shared (the caller may keep a handle, e.g. to evaluate an edge cost);
/// they must not change their keys or maxRows() while in the problem.
/// Thread-safety: none; one thread per Problem. Not copyable or movable (the cache points back
/// at its Problem); hold it by std::unique_ptr if it must move.
class Problem {
 public:
  /// @param block_dim size of every variable block, >= 1.
  explicit Problem(int block_dim);
  Problem(const Problem&) = delete;
  Problem& operator=(const Problem&) = delete;

  int blockDim() const { return values_.blockDim(); }

  // ---- variables -------------------------------------------------------------------------
  /// Add a variable with its initial value (the warm start). @throws std::invalid_argument if the
  /// key exists or the size is not blockDim().
  void addVariable(Key key, const Eigen::Ref<const Eigen::VectorXd>& initial);
  bool hasVariable(Key key) const { return values_.exists(key); }
  /// Remove a variable and every factor touching it. @return number of factors removed;
  /// 0 (and no change) if the key is unknown.
  std::size_t removeVariable(Key key);
  /// Batch form of removeVariable, O(#factors + #keys). @return number of factors removed.
  std::size_t removeVariables(const std::vector<Key>& keys);
  /// Remove every factor touching one of `keys` but keep the variables (they become free and
  /// unconstrained: zero gradient, so the optimiser leaves them where they are). Cheaper than
  /// removeVariables() for the solver: the variables' slots do not move, so the normal-equation
  /// pattern and the linear solver's analysis stay valid. O(#factors + #keys).
  /// @return number of factors removed.
  std::size_t removeFactorsTouching(const std::vector<Key>& keys);
  std::size_t numVariables() const { return values_.size(); }

  /// Current values (read). Slot order = column order of the linear system.
  const Values& values() const { return values_; }
  /// Writable block of one variable (changes values, not structure).
  Eigen::Map<Eigen::VectorXd> value(Key key) { return values_.at(key); }
  Eigen::Map<const Eigen::VectorXd> value(Key key) const { return values_.at(key); }
  /// All values in slot order, writable (for optimisers; the size must not change).
  Eigen::VectorXd& valueData() { return values_.data(); }

  // ---- factors ---------------------------------------------------------------------------
  /// Add a factor. @throws std::invalid_argument if it is null or one of its keys is not a
  /// variable of this problem. @return its stable id.
  FactorId addFactor(std::shared_ptr<const Factor> factor);
  /// Room for this many factors in total without regrowing the factor table (a graph builder
  /// that knows its size avoids repeated rehashing).
  void reserveFactors(std::size_t count);
  /// @return false if the id is unknown.
  bool removeFactor(FactorId id);
  bool hasFactor(FactorId id) const { return factor_index_.count(id) != 0; }
  /// The factor with this id, or nullptr.
  std::shared_ptr<const Factor> factor(FactorId id) const;
  /// Ids of all factors, in the problem's internal (assembly) order.
  std::vector<FactorId> factorIds() const;
  /// Ids of the factors touching `key` (O(#factors)).
  std::vector<FactorId> factorsOf(Key key) const;
  std::size_t numFactors() const { return factors_.size(); }

  // ---- evaluation ------------------------------------------------------------------------
  /// Total cost sum 0.5 ||e_k||^2 at the current values (allocates scratch; not for hot loops).
  double cost() const;
  /// Cost 0.5 ||e||^2 of one factor at the current values. @throws std::out_of_range if unknown.
  double factorCost(FactorId id) const;

  /// Incremented by every structural change (variables or factors added/removed).
  std::uint64_t structureVersion() const { return version_; }
  /// Incremented when variables are added or removed (not for factor-only changes): while it
  /// stays, every variable keeps its slot.
  std::uint64_t variablesVersion() const { return variables_version_; }

  /// The normal-equation cache, its pattern brought up to date with the structure.
  NormalEquations& normalEquations();
  /// How many times the normal-equation pattern has been (re)built for this problem.
  std::size_t patternBuilds() const { return normal_.patternBuilds(); }
  /// How many structure changes kept the pattern (NormalEquations::patternReuses()).
  std::size_t patternReuses() const { return normal_.patternReuses(); }

 private:
  friend class NormalEquations;
  struct FactorEntry {
    FactorId id;
    std::shared_ptr<const Factor> factor;
  };
  void eraseFactorAt(std::size_t index);
  // The keys that are variables of this problem.
  std::unordered_set<Key> existingKeys(const std::vector<Key>& keys) const;
  // Removes the factors touching any key of `doomed`; returns how many.
  std::size_t eraseFactorsTouching(const std::unordered_set<Key>& doomed);

  Values values_;
  std::vector<FactorEntry> factors_;
  std::unordered_map<FactorId, std::size_t> factor_index_;
  FactorId next_factor_id_ = 0;
  std::uint64_t version_ = 1;
  std::uint64_t variables_version_ = 1;
  NormalEquations normal_;
};

}  // namespace posh::solver
