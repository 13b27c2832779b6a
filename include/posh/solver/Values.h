#pragma once
/// @file
/// Variable storage of the sparse core: blocks of one fixed size, stored contiguously.

#include <Eigen/Core>

#include <cstddef>
#include <unordered_map>
#include <vector>

#include "posh/solver/Types.h"

namespace posh::solver {

/// Variable blocks of size blockDim(), addressed by stable Key, stored back to back in one
/// Eigen::VectorXd in *slot* order. The slot order is also the column order of the linear system.
/// Erasing moves the last block into the freed slot (O(1)), so slots — unlike keys — are not
/// stable across erase(). Maps returned by at() are invalidated by insert()/erase().
/// Not thread-safe for concurrent modification; concurrent reads are fine.
class Values {
 public:
  /// @param block_dim size of every block, >= 1.
  explicit Values(int block_dim);

  int blockDim() const { return block_dim_; }
  std::size_t size() const { return slot_keys_.size(); }
  bool empty() const { return slot_keys_.empty(); }
  bool exists(Key key) const { return slots_.count(key) != 0; }

  /// Add a block. @throws std::invalid_argument if the key exists or value has the wrong size.
  void insert(Key key, const Eigen::Ref<const Eigen::VectorXd>& value);
  /// Remove a block. @return false if the key did not exist.
  bool erase(Key key);
  void clear();

  /// The block of `key`. @throws std::out_of_range if absent.
  Eigen::Map<Eigen::VectorXd> at(Key key);
  Eigen::Map<const Eigen::VectorXd> at(Key key) const;

  /// Slot of `key` (its block index in data()). @throws std::out_of_range if absent.
  int slot(Key key) const;
  /// Key stored in `slot`.
  Key keyAt(int slot) const { return slot_keys_[static_cast<std::size_t>(slot)]; }
  /// Keys in slot order.
  const std::vector<Key>& keys() const { return slot_keys_; }

  /// All blocks, slot after slot: size() * blockDim() doubles.
  const Eigen::VectorXd& data() const { return data_; }
  Eigen::VectorXd& data() { return data_; }

 private:
  int block_dim_;
  Eigen::VectorXd data_;
  std::vector<Key> slot_keys_;
  std::unordered_map<Key, int> slots_;
};

}  // namespace posh::solver
