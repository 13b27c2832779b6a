#include "posh/solver/Problem.h"

#include <stdexcept>
#include <string>
#include <unordered_set>

namespace posh::solver {

Problem::Problem(int block_dim) : values_(block_dim), normal_(*this) {}

void Problem::addVariable(Key key, const Eigen::Ref<const Eigen::VectorXd>& initial) {
  values_.insert(key, initial);
  ++version_;
  ++variables_version_;
}

std::size_t Problem::removeVariable(Key key) {
  return removeVariables({key});
}

std::size_t Problem::eraseFactorsTouching(const std::unordered_set<Key>& doomed) {
  std::size_t removed = 0;
  for (std::size_t i = 0; i < factors_.size();) {
    bool touches = false;
    for (Key k : factors_[i].factor->keys()) touches = touches || doomed.count(k) != 0;
    if (touches) {
      eraseFactorAt(i);  // moves the last factor into i: re-examine i
      ++removed;
    } else {
      ++i;
    }
  }
  return removed;
}

std::unordered_set<Key> Problem::existingKeys(const std::vector<Key>& keys) const {
  std::unordered_set<Key> set;
  for (Key k : keys)
    if (values_.exists(k)) set.insert(k);
  return set;
}

std::size_t Problem::removeVariables(const std::vector<Key>& keys) {
  const std::unordered_set<Key> doomed = existingKeys(keys);
  if (doomed.empty()) return 0;
  const std::size_t removed = eraseFactorsTouching(doomed);
  for (Key k : doomed) values_.erase(k);
  ++version_;
  ++variables_version_;
  return removed;
}

std::size_t Problem::removeFactorsTouching(const std::vector<Key>& keys) {
  const std::unordered_set<Key> doomed = existingKeys(keys);
  const std::size_t removed = doomed.empty() ? 0 : eraseFactorsTouching(doomed);
  if (removed > 0) ++version_;
  return removed;
}

void Problem::reserveFactors(std::size_t count) {
  factors_.reserve(count);
  factor_index_.reserve(count);
}

FactorId Problem::addFactor(std::shared_ptr<const Factor> factor) {
  if (!factor) throw std::invalid_argument("Problem::addFactor: null factor");
  for (Key k : factor->keys())
    if (!values_.exists(k))
      throw std::invalid_argument("Problem::addFactor: unknown variable key " + std::to_string(k));
  const FactorId id = next_factor_id_++;
  factor_index_.emplace(id, factors_.size());
  factors_.push_back({id, std::move(factor)});
  ++version_;
  return id;
}

void Problem::eraseFactorAt(std::size_t index) {
  factor_index_.erase(factors_[index].id);
  if (index + 1 != factors_.size()) {
    factors_[index] = std::move(factors_.back());
    factor_index_[factors_[index].id] = index;
  }
  factors_.pop_back();
}

bool Problem::removeFactor(FactorId id) {
  const auto it = factor_index_.find(id);
  if (it == factor_index_.end()) return false;
  eraseFactorAt(it->second);
  ++version_;
  return true;
}

std::shared_ptr<const Factor> Problem::factor(FactorId id) const {
  const auto it = factor_index_.find(id);
  return it == factor_index_.end() ? nullptr : factors_[it->second].factor;
}

std::vector<FactorId> Problem::factorIds() const {
  std::vector<FactorId> ids;
  ids.reserve(factors_.size());
  for (const auto& f : factors_) ids.push_back(f.id);
  return ids;
}

std::vector<FactorId> Problem::factorsOf(Key key) const {
  std::vector<FactorId> ids;
  for (const auto& f : factors_)
    for (Key k : f.factor->keys())
      if (k == key) ids.push_back(f.id);
  return ids;
}

namespace {
double evaluateOne(const Factor& f, const Values& values) {
  const double* x[Factor::kMaxKeys];
  for (std::size_t k = 0; k < f.keys().size(); ++k)
    x[k] = values.data().data() + values.slot(f.keys()[k]) * values.blockDim();
  std::vector<double> e(static_cast<std::size_t>(f.maxRows()));
  const int rows = f.evaluate(x, values.blockDim(), e.data(), nullptr);
  double c = 0.0;
  for (int r = 0; r < rows; ++r)
    c += e[static_cast<std::size_t>(r)] * e[static_cast<std::size_t>(r)];
  return 0.5 * c;
}
}  // namespace

double Problem::cost() const {
  double c = 0.0;
  for (const auto& f : factors_) c += evaluateOne(*f.factor, values_);
  return c;
}

double Problem::factorCost(FactorId id) const {
  const auto it = factor_index_.find(id);
  if (it == factor_index_.end())
    throw std::out_of_range("Problem::factorCost: unknown factor " + std::to_string(id));
  return evaluateOne(*factors_[it->second].factor, values_);
}

NormalEquations& Problem::normalEquations() {
  normal_.sync();
  return normal_;
}

}  // namespace posh::solver
