// An LM iteration does not allocate: optimize() may allocate a fixed amount per call (its
// summary, the history's one reservation), but running more iterations must not add any.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <atomic>
#include <memory>

#include "SolverTestFactors.h"
#include "posh/solver/LevenbergMarquardt.h"
#include "posh/solver/Problem.h"

extern std::atomic<long> g_allocations;

namespace {

using namespace posh::solver;
using namespace posh::solver::testing;

// A nonlinear problem that needs many iterations: a ring of range factors between 2D points,
// one anchored, started far from the optimum.
void buildRing(Problem& p) {
  constexpr int kPoints = 12;
  for (Key k = 0; k < kPoints; ++k) {
    const double a = 0.3 * k;
    p.addVariable(k, Eigen::Vector2d(3.0 * std::cos(a) + 0.5 * (k % 3), 2.0 * std::sin(a)));
  }
  p.addFactor(std::make_shared<TestPrior>(0, Eigen::Vector2d(3.0, 0.0), 0.01));
  for (Key k = 0; k < kPoints; ++k) {
    p.addFactor(std::make_shared<RangeFactor>(k, (k + 1) % kPoints, 1.0, 0.1));
    p.addFactor(std::make_shared<RangeFactor>(k, (k + 3) % kPoints, 2.5, 0.1));
  }
  p.addFactor(std::make_shared<RosenbrockFactor>(5));
}

// Allocations of one optimize() from the same initial values with max_iterations iterations.
long allocationsOf(int max_iterations, bool record_history, int* iterations) {
  Problem p(2);
  buildRing(p);
  LevenbergMarquardtOptions o;
  o.relative_tolerance = o.absolute_tolerance = o.gradient_tolerance = o.step_tolerance = 0.0;
  o.max_iterations = max_iterations;
  o.record_history = record_history;
  LevenbergMarquardt lm(o);
  const Eigen::VectorXd x0 = p.valueData();
  lm.optimize(p);  // pattern, symbolic analysis and work vectors: first-call costs
  p.valueData() = x0;
  const long before = g_allocations.load();
  const LevenbergMarquardtSummary s = lm.optimize(p);
  const long allocations = g_allocations.load() - before;
  *iterations = s.iterations;
  return allocations;
}

TEST(LmAllocations, IterationsDoNotAllocate) {
  for (const bool history : {true, false}) {
    SCOPED_TRACE(history ? "with history" : "without history");
    int few_iterations = 0, many_iterations = 0;
    const long few = allocationsOf(2, history, &few_iterations);
    const long many = allocationsOf(25, history, &many_iterations);
    ASSERT_EQ(few_iterations, 2);
    // The comparison only means something if the longer run really iterated more.
    ASSERT_GT(many_iterations, 10);
    EXPECT_EQ(many, few) << few_iterations << " iterations: " << few << " allocations, "
                         << many_iterations << ": " << many;
  }
}

}  // namespace
