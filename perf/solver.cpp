// Benchmarks of the sparse LM core on GP-chain systems (docs/design.md §7, issue "GP factor graph
// with a sparse Levenberg-Marquardt core"). Run in Release:
//   build/perf_solver --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// - BM_Factorize: numeric factorisation only (pattern analysed once, outside the loop) of the
//   damped normal matrix of a single GP chain, 2D (blocks of 4), 400 .. 16000 unknowns.
// - BM_FactorizeMultiChain: 4 chains sharing start and goal with cross edges; the shared start is
//   slot 0, so natural ordering fills in; counters report nnz(L) with AMD and natural ordering.
// - BM_LinearizeChain: assembly of J^T J, J^T e with the fixed-size vs dynamic-size kernels.
// - BM_LmIteration: one full LM iteration (linearise, damp, factorise, solve, evaluate) on
//   4 chains x 20 states.
// - BM_LmSolveChain: a complete LM solve of one chain vs the number of support states.

#include <benchmark/benchmark.h>

#include <Eigen/SparseCholesky>

#include <memory>
#include <random>
#include <string>

#include "posh/factors/GpPriorFactor.h"
#include "posh/factors/PriorFactor.h"
#include "posh/solver/BlockCholeskySolver.h"
#include "posh/solver/LevenbergMarquardt.h"
#include "posh/solver/LinearSolver.h"
#include "posh/solver/Problem.h"

namespace {

using namespace posh;
constexpr int D = 2;
constexpr double kDt = 0.5;

gp::State<D> state(double px, double py, double vx, double vy) {
  gp::State<D> x;
  x << px, py, vx, vy;
  return x;
}

// A single chain of `states` support states from (0, 0) to (L, 0), initialised with noise.
std::unique_ptr<solver::Problem> makeChain(int states, unsigned seed = 1) {
  auto p = std::make_unique<solver::Problem>(2 * D);
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 0.5);
  const double T = (states - 1) * kDt, L = 20.0;
  for (int k = 0; k < states; ++k)
    p->addVariable(k, state(L * k / (states - 1) + g(rng), g(rng), L / T, 0.0));
  p->addFactor(std::make_shared<factors::PriorFactor>(0, state(0, 0, 0, 0), 1e-4));
  p->addFactor(std::make_shared<factors::PriorFactor>(states - 1, state(L, 0, 0, 0), 1e-4));
  for (int k = 0; k + 1 < states; ++k)
    p->addFactor(std::make_shared<factors::GpPriorFactor<D>>(k, k + 1, kDt));
  return p;
}

// `chains` chains of `inner` states between a shared start (key 0, slot 0) and goal (key 1),
// chain c offset laterally, with cross edges (c, j) -> (c+1, j+1) and (c+1, j) -> (c, j+1) at
// every layer (Q_I = 10).
std::unique_ptr<solver::Problem> makeMultiChain(int chains, int inner) {
  auto p = std::make_unique<solver::Problem>(2 * D);
  const double L = 20.0, T = (inner + 1) * kDt;
  p->addVariable(0, state(0, 0, 0, 0));
  auto key = [inner](int c, int j) -> solver::Key {  // j = 1..inner
    return 2 + static_cast<solver::Key>(c * inner + (j - 1));
  };
  for (int c = 0; c < chains; ++c)
    for (int j = 1; j <= inner; ++j)
      p->addVariable(key(c, j), state(L * j / (inner + 1), 2.0 * (c - 1.5), L / T, 0.0));
  p->addVariable(1, state(L, 0, 0, 0));
  p->addFactor(std::make_shared<factors::PriorFactor>(0, state(0, 0, 0, 0), 1e-4));
  p->addFactor(std::make_shared<factors::PriorFactor>(1, state(L, 0, 0, 0), 1e-4));
  auto node = [&](int c, int j) -> solver::Key {
    return j == 0 ? 0 : (j == inner + 1 ? 1 : key(c, j));
  };
  for (int c = 0; c < chains; ++c)
    for (int j = 0; j <= inner; ++j)
      p->addFactor(std::make_shared<factors::GpPriorFactor<D>>(node(c, j), node(c, j + 1), kDt));
  for (int c = 0; c + 1 < chains; ++c)
    for (int j = 1; j + 1 <= inner; ++j) {
      p->addFactor(std::make_shared<factors::GpPriorFactor<D>>(
          node(c, j), node(c + 1, j + 1), kDt, gp::SpaceMatrix<D>::Identity(), 10.0));
      p->addFactor(std::make_shared<factors::GpPriorFactor<D>>(
          node(c + 1, j), node(c, j + 1), kDt, gp::SpaceMatrix<D>::Identity(), 10.0));
    }
  return p;
}

// Linearise and apply Marquardt damping (lambda 1e-5), as LM's first iteration does.
const Eigen::SparseMatrix<double>& dampedMatrix(solver::Problem& p) {
  solver::NormalEquations& ne = p.normalEquations();
  ne.linearize(p.values().data());
  ne.setDamping(1e-5 * ne.hessianDiagonal().cwiseMax(1e-6));
  return ne.matrix();
}

const char* kBackEnds[] = {"cholmod", "cholmod_supernodal", "eigen_ldlt", "block_cholesky"};

void BM_Factorize(benchmark::State& st) {
  const std::string name = kBackEnds[st.range(0)];
  const int unknowns = static_cast<int>(st.range(1));
  auto p = makeChain(unknowns / (2 * D));
  const auto& A = dampedMatrix(*p);
  auto solver = solver::makeLinearSolver(name);
  solver->analyzePattern(A, 2 * D);
  for (auto _ : st) benchmark::DoNotOptimize(solver->factorize(A));
  st.SetLabel(name);
  st.counters["unknowns"] = unknowns;
}
BENCHMARK(BM_Factorize)
    ->ArgsProduct({{0, 1, 2, 3}, {400, 2000, 4000, 16000}})
    ->Unit(benchmark::kMicrosecond);

void BM_AnalyzePattern(benchmark::State& st) {
  const std::string name = kBackEnds[st.range(0)];
  auto p = makeChain(static_cast<int>(st.range(1)) / (2 * D));
  const auto& A = dampedMatrix(*p);
  auto solver = solver::makeLinearSolver(name);
  for (auto _ : st) solver->analyzePattern(A, 2 * D);
  st.SetLabel(name);
}
BENCHMARK(BM_AnalyzePattern)->ArgsProduct({{0, 1, 2, 3}, {2000}})->Unit(benchmark::kMicrosecond);

// range(0): back-end index, or 4 = Eigen SimplicialLDLT with natural ordering (no AMD).
void BM_FactorizeMultiChain(benchmark::State& st) {
  auto p = makeMultiChain(4, 100);  // 402 states, 1608 unknowns
  const auto& A = dampedMatrix(*p);
  if (st.range(0) == 4) {
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Upper, Eigen::NaturalOrdering<int>>
        natural;
    natural.analyzePattern(A);
    for (auto _ : st) {
      natural.factorize(A);
      benchmark::DoNotOptimize(natural.info());
    }
    st.SetLabel("eigen_ldlt_natural_ordering");
    st.counters["nnzL"] = static_cast<double>(natural.matrixL().nestedExpression().nonZeros());
  } else {
    const std::string name = kBackEnds[st.range(0)];
    auto solver = solver::makeLinearSolver(name);
    solver->analyzePattern(A, 2 * D);
    for (auto _ : st) benchmark::DoNotOptimize(solver->factorize(A));
    st.SetLabel(name);
    if (const auto* block = dynamic_cast<const solver::BlockCholeskySolver*>(solver.get()))
      st.counters["nnzL_blocks"] = static_cast<double>(block->factorBlocks());
    if (name == "eigen_ldlt") {
      Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Upper, Eigen::AMDOrdering<int>> amd(
          A);
      st.counters["nnzL"] = static_cast<double>(amd.matrixL().nestedExpression().nonZeros());
    }
  }
  st.counters["nnzA_upper"] = static_cast<double>(A.nonZeros());
  st.counters["unknowns"] = static_cast<double>(A.rows());
}
BENCHMARK(BM_FactorizeMultiChain)->DenseRange(0, 4)->Unit(benchmark::kMicrosecond);

void BM_LinearizeChain(benchmark::State& st) {
  auto p = makeChain(1000);
  solver::NormalEquations& ne = p->normalEquations();
  ne.setFixedSizeKernels(st.range(0) != 0);
  for (auto _ : st) benchmark::DoNotOptimize(ne.linearize(p->values().data()));
  st.SetLabel(st.range(0) ? "fixed-size kernel" : "dynamic-size kernel");
  st.counters["states"] = 1000;
}
BENCHMARK(BM_LinearizeChain)->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);

void BM_LmIteration(benchmark::State& st) {
  const std::string name = kBackEnds[st.range(0)];
  auto p = makeMultiChain(4, 20);
  const Eigen::VectorXd x0 = p->values().data();
  solver::LevenbergMarquardtOptions o;
  o.linear_solver = name;
  o.max_iterations = 1;
  o.record_history = false;
  solver::LevenbergMarquardt lm(o);
  lm.optimize(*p);  // pattern + analysis outside the timed loop
  double lin = 0, fact = 0, solve = 0, eval = 0;
  for (auto _ : st) {
    p->valueData() = x0;  // 82 x 4 doubles: negligible next to the iteration
    const auto s = lm.optimize(*p);
    lin += s.time_linearize;
    fact += s.time_factorize;
    solve += s.time_solve;
    eval += s.time_evaluate;
  }
  // Mean wall time per iteration of each phase [us].
  const double it = static_cast<double>(st.iterations());
  st.counters["linearize_us"] = 1e6 * lin / it;
  st.counters["factorize_us"] = 1e6 * fact / it;
  st.counters["solve_us"] = 1e6 * solve / it;
  st.counters["evaluate_us"] = 1e6 * eval / it;
  st.SetLabel(name);
  st.counters["unknowns"] = static_cast<double>(x0.size());
}
BENCHMARK(BM_LmIteration)->DenseRange(0, 3)->Unit(benchmark::kMicrosecond);

// range(0): support states; range(1): 0 = solve to convergence (default tolerances), k > 0 =
// exactly k iterations (separates the cost per iteration from the iteration count).
void BM_LmSolveChain(benchmark::State& st) {
  const int states = static_cast<int>(st.range(0));
  auto p = makeChain(states);
  const Eigen::VectorXd x0 = p->values().data();
  solver::LevenbergMarquardtOptions o;
  o.record_history = false;
  if (st.range(1) > 0) {
    o.max_iterations = static_cast<int>(st.range(1));
    o.relative_tolerance = o.gradient_tolerance = o.step_tolerance = 0.0;
  }
  solver::LevenbergMarquardt lm(o);
  lm.optimize(*p);
  int iterations = 0;
  for (auto _ : st) {
    p->valueData() = x0;
    iterations = lm.optimize(*p).iterations;
  }
  st.counters["states"] = states;
  st.counters["iterations"] = iterations;
  // CPU time per support state, and per state and LM iteration.
  st.counters["per_state"] = benchmark::Counter(
      states, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  st.counters["per_state_iter"] = benchmark::Counter(
      static_cast<double>(states) * iterations,
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_LmSolveChain)
    ->ArgsProduct({{25, 50, 100, 200, 400, 800, 1600}, {0, 5}})
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
