#pragma once
// Wall-clock planning budgets of tests whose outcome depends on how much the planner gets done
// in that time (an online episode's success, say). POSH_TEST_TIME_SCALE comes from the build: 1
// normally, 5 in a sanitizer build (CMakeLists.txt), whose code runs several times slower.

namespace posh::test {

/// `seconds` of planning on an uninstrumented Release build, scaled for this build.
constexpr double planningBudget(double seconds) {
  return seconds * POSH_TEST_TIME_SCALE;
}

}  // namespace posh::test
