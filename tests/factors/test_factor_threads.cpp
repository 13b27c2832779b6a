// The thread-safety contract of solver::Factor::evaluate (posh/solver/Factor.h): the factors
// that are pure arithmetic (priors, GP priors, workspace bounds) give the same error and
// Jacobians when one object is evaluated from several threads at once as when evaluated alone.
// (Obstacle factors are excluded by the contract: they inherit their DistanceSource's
// thread-safety.) Run under TSan this also shows the absence of data races.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <atomic>
#include <memory>
#include <thread>
#include <vector>

#include "posh/factors/GpPriorFactor.h"
#include "posh/factors/PriorFactor.h"
#include "posh/factors/WorkspaceBoundsFactor.h"

namespace {

using posh::solver::Factor;

// Error and Jacobian rows of one evaluation at the block values `blocks`.
std::vector<double> evaluateOnce(const Factor& f, const std::vector<Eigen::VectorXd>& blocks,
                                 int block_dim) {
  std::vector<const double*> x;
  for (const auto& b : blocks) x.push_back(b.data());
  std::vector<double> error(f.maxRows());
  std::vector<std::vector<double>> jac(blocks.size(), std::vector<double>(f.maxRows() * block_dim));
  std::vector<double*> jp;
  for (auto& j : jac) jp.push_back(j.data());
  const int rows = f.evaluate(x.data(), block_dim, error.data(), jp.data());
  std::vector<double> out(error.begin(), error.begin() + rows);
  for (const auto& j : jac) out.insert(out.end(), j.begin(), j.begin() + rows * block_dim);
  return out;
}

void expectConcurrentEqualsSerial(const Factor& f, int block_dim) {
  // A different point per task, so threads do not all compute the same thing.
  constexpr int kPoints = 64;
  std::vector<std::vector<Eigen::VectorXd>> points;
  std::vector<std::vector<double>> serial;
  for (int i = 0; i < kPoints; ++i) {
    std::vector<Eigen::VectorXd> blocks;
    for (std::size_t k = 0; k < f.keys().size(); ++k) {
      blocks.push_back(Eigen::VectorXd::LinSpaced(block_dim, -3.0 + 0.1 * i, 2.0 + 0.05 * k));
    }
    serial.push_back(evaluateOnce(f, blocks, block_dim));
    points.push_back(std::move(blocks));
  }
  std::atomic<int> mismatches{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int repeat = 0; repeat < 50; ++repeat) {
        for (int i = 0; i < kPoints; ++i) {
          const int p = (i + 17 * t) % kPoints;
          if (evaluateOnce(f, points[p], block_dim) != serial[p]) ++mismatches;
        }
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(mismatches.load(), 0);
}

TEST(FactorThreads, PriorFactorIsSafeToEvaluateConcurrently) {
  const posh::factors::PriorFactor f(0, Eigen::VectorXd::Constant(4, 0.5), 0.1);
  expectConcurrentEqualsSerial(f, 4);
}

TEST(FactorThreads, GpPriorFactorIsSafeToEvaluateConcurrently) {
  const posh::factors::GpPriorFactor<2> f(0, 1, 0.5);
  expectConcurrentEqualsSerial(f, 4);
}

TEST(FactorThreads, WorkspaceBoundsFactorIsSafeToEvaluateConcurrently) {
  const posh::factors::WorkspaceBoundsFactor<2> f(0, Eigen::Vector3d(-1, -1, 0),
                                                  Eigen::Vector3d(1, 1, 0), 0.1, 0.1);
  expectConcurrentEqualsSerial(f, 4);
}

}  // namespace
