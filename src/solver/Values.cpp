#include "posh/solver/Values.h"

#include <stdexcept>
#include <string>

namespace posh::solver {

Values::Values(int block_dim) : block_dim_(block_dim) {
  if (block_dim < 1) throw std::invalid_argument("Values: block_dim must be >= 1");
}

void Values::insert(Key key, const Eigen::Ref<const Eigen::VectorXd>& value) {
  if (value.size() != block_dim_)
    throw std::invalid_argument("Values::insert: block of size " + std::to_string(value.size()) +
                                ", expected " + std::to_string(block_dim_));
  if (!slots_.emplace(key, static_cast<int>(slot_keys_.size())).second)
    throw std::invalid_argument("Values::insert: key " + std::to_string(key) + " exists");
  slot_keys_.push_back(key);
  // conservativeResize keeps the old blocks; amortisation is not worth it here, insertions happen
  // when the graph is built or grown, not per iteration.
  data_.conservativeResize(static_cast<Eigen::Index>(slot_keys_.size()) * block_dim_);
  data_.tail(block_dim_) = value;
}

bool Values::erase(Key key) {
  const auto it = slots_.find(key);
  if (it == slots_.end()) return false;
  const int slot = it->second;
  const int last = static_cast<int>(slot_keys_.size()) - 1;
  if (slot != last) {
    data_.segment(slot * block_dim_, block_dim_) = data_.segment(last * block_dim_, block_dim_);
    slot_keys_[static_cast<std::size_t>(slot)] = slot_keys_.back();
    slots_[slot_keys_[static_cast<std::size_t>(slot)]] = slot;
  }
  slot_keys_.pop_back();
  slots_.erase(it);
  data_.conservativeResize(static_cast<Eigen::Index>(slot_keys_.size()) * block_dim_);
  return true;
}

void Values::clear() {
  data_.resize(0);
  slot_keys_.clear();
  slots_.clear();
}

int Values::slot(Key key) const {
  const auto it = slots_.find(key);
  if (it == slots_.end())
    throw std::out_of_range("Values: no variable with key " + std::to_string(key));
  return it->second;
}

Eigen::Map<Eigen::VectorXd> Values::at(Key key) {
  return Eigen::Map<Eigen::VectorXd>(data_.data() + slot(key) * block_dim_, block_dim_);
}

Eigen::Map<const Eigen::VectorXd> Values::at(Key key) const {
  return Eigen::Map<const Eigen::VectorXd>(data_.data() + slot(key) * block_dim_, block_dim_);
}

}  // namespace posh::solver
