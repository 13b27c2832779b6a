#pragma once
// Wall-clock figures in tests, written for an uninstrumented Release build and scaled here for
// this one. POSH_TEST_TIME_SCALE comes from the build: 1 normally, 5 in a sanitizer build
// (CMakeLists.txt), whose code runs several times slower.

namespace posh::test {

/// `seconds` of planning on an uninstrumented Release build, scaled for this build: budgets of
/// tests whose outcome depends on how much the planner gets done in that time (an online
/// episode's success, say).
constexpr double planningBudget(double seconds) {
  return seconds * POSH_TEST_TIME_SCALE;
}

/// An upper bound on elapsed wall time (any unit) that holds on an uninstrumented Release build,
/// scaled for this build: "returns within 50 ms", "a hostile file is refused within 5 s".
constexpr double wallClockBound(double bound) {
  return bound * POSH_TEST_TIME_SCALE;
}

}  // namespace posh::test
