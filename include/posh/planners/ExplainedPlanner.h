#pragma once
/// @file
/// What POSH's own planners (the graph planners, ORCA) say beyond OMPL's booleans: why setup()
/// failed, and why a parameter value is rejected (OMPL's setParam only logs it and returns
/// false). The registry's applyParameters and the benchmark's set-up check ask through it.

#include <string>

namespace posh::planners {

class ExplainedPlanner {
 public:
  virtual ~ExplainedPlanner() = default;
  /// Why setup() failed; "" when it did not (or has not run).
  virtual const std::string& setupError() const = 0;
  /// Sets a declared parameter from text, strictly parsed and range-checked. "" on success,
  /// else the reason (naming the parameter and its range); nothing changes then.
  virtual std::string setParameter(const std::string& name, const std::string& value) = 0;
};

}  // namespace posh::planners
