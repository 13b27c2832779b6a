// Benchmarks of the graph planners end to end, through the OMPL interface (Release, one core):
//   taskset -c 0 build/perf_planners --benchmark_min_time=1
//
// - BM_Gpmp2MultiObstacle: a full GPMP2 solve on scenes/multi_obstacle.yaml (support_states 20,
//   check_inter 5, straight-line initialisation), planner->clear() between solves. Target:
//   median <= 0.5 ms.
// - BM_LmIteration: one LM iteration (linearise, damp, factorise, solve, evaluate, re-linearise
//   if accepted) of a converged TrajectoryGraph of 4 chains x 20 states with every obstacle
//   factor, on a real scene (wall time, no other work in the loop).
// - BM_Gpmp2SupportStates: GPMP2 time vs the number of support states (10 .. 160, same 10 s
//   horizon); should be ~linear. Counter us_per_iteration removes the iteration-count effect.
// - BM_PoshForestFirstSolve / BM_PoshForestReplan: POSH (chains 4, interconnect_ratio 0.5) on
//   every scenes/forest_*.yaml, the first solve at t = 0, and a warm-started replan after one
//   committed step (the scene advances by dt, the new start is the planned state at t = dt, as
//   tests/planners/test_posh.cpp ReplansOnlineThroughTheProblemDefinition does). The last
//   argument value (13) pools all 13 scenes. Targets: t = 0 <= 10 ms, replan <= 2 ms median.
//   The second argument is the planner's `prediction`: 0 none (the paper), 1 constant_velocity,
//   2 oracle; the target for 1 is within 1.3x of 0 (BM_PoshForestReplan/14/1 vs /14/0).
//   BM_PoshForestReplanKeepClasses: the same replan with class keeping attempting a regrowth at
//   the commit (keep_classes 1, regrow_period 1), pooled forests, prediction none / cv.
//   BM_PoshForest{FirstSolve,Replan}TunedLm, BM_PoshChainsTunedLm: the same with the opt-in LM
//   damping (lm_lambda_policy gain_ratio, and for the replans lm_warm_damping 1);
//   BM_PoshForest{FirstSolve,Replan}FloorLm, BM_PoshChains{,Pooled}FloorLm: lm_lambda_policy
//   rejected_floor (opt-in).
// - BM_OrcaCrowdStep: one ORCA solve (neighbours, half-planes, velocity program) on
//   scenes/tracks/building_recording.yaml, the robot on its straight line at every 0.5 s of the
//   recording, the people at that time: Time is the whole recording (360 solves), median_ms /
//   p95_ms per solve, neighbours the obstacles within 10 m per solve.
// - BM_PoshChains / BM_PoshLayers: POSH first-solve time vs chains {1, 2, 4, 8} and vs the number
//   of layers (support states) on forest_01; BM_PoshChainsPooled: vs chains over all 13 forests.
//
// Every benchmark times each solve itself, in CPU time of the benchmark thread (the planners are
// single-threaded; on a shared machine wall time also counts time spent descheduled), and reports
// the median and 95th percentile (nearest rank) as counters median_ms / p95_ms (Google
// Benchmark's Time column is the mean of the same manual times), plus the LM iteration count and
// where the LM's wall time went (pat_us pattern rebuild, ana_us symbolic analysis, lin_us first
// linearisation, fac_us factorisations, sol_us solves, eval_us trial points, lm_us all of it):
// of the last solve, or for the forest benchmarks the means per solve.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/util/Console.h>

#include "posh/graph/TrajectoryGraph.h"
#include "posh/ompl_bridge/OmplScene.h"
#include "posh/planners/GraphPlanner.h"
#include "posh/planners/PlannerRegistry.h"
#include "posh/scene/DynamicScene.h"
#include "posh/scene/SceneDistance.h"
#include "posh/scene/SceneLoader.h"
#include "posh/util/Limits.h"

namespace {

namespace ob = ompl::base;
using namespace posh;

std::shared_ptr<const scene::Scene> loadScene(const std::string& name) {
  static std::map<std::string, std::shared_ptr<const scene::Scene>> cache;
  auto& s = cache[name];
  if (!s) {
    s = std::make_shared<const scene::Scene>(
        scene::loadScene(std::string(POSH_SOURCE_DIR) + "/scenes/" + name + ".yaml"));
  }
  return s;
}

std::string forestName(int i) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "forest_%02d", i);
  return buf;
}

// CPU time of the calling thread [s]. The planners are single-threaded, so this is the solve's
// cost without the time the thread spent descheduled: on a shared, loaded machine wall time
// measured 2-4x the CPU time and varied run to run, CPU time did not.
double threadSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Per-solve times; reports median and p95 (nearest rank) in milliseconds.
class Samples {
 public:
  void add(double seconds) { v_.push_back(seconds); }
  void report(benchmark::State& st, const std::string& prefix = "") {
    if (v_.empty()) return;
    std::vector<double> s = v_;
    std::sort(s.begin(), s.end());
    auto rank = [&](double q) {
      const std::size_t k = static_cast<std::size_t>(std::ceil(q * static_cast<double>(s.size())));
      return s[std::min(s.size() - 1, k == 0 ? 0 : k - 1)];
    };
    st.counters[prefix + "median_ms"] = 1e3 * rank(0.5);
    st.counters[prefix + "p95_ms"] = 1e3 * rank(0.95);
    st.counters[prefix + "samples"] = static_cast<double>(s.size());
  }

 private:
  std::vector<double> v_;
};

// A scene, its OMPL space information, a problem definition with the scene's start and goal, and
// one of our planners allocated by name, parameters applied, set up.
struct Setup {
  std::shared_ptr<scene::DynamicScene> dyn;
  ob::SpaceInformationPtr si;
  ob::ProblemDefinitionPtr pdef;
  std::shared_ptr<planners::GraphPlanner> planner;

  Setup(const std::string& scene_name, const std::string& planner_name,
        const std::map<std::string, std::string>& params) {
    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
    dyn = std::make_shared<scene::DynamicScene>(loadScene(scene_name));
    si = ompl_bridge::makeSpaceInformation(dyn);
    pdef = std::make_shared<ob::ProblemDefinition>(si);
    resetStart();
    planner = std::dynamic_pointer_cast<planners::GraphPlanner>(
        planners::allocatePlanner(planner_name, si));
    planners::applyParameters(*planner, params);
    planner->setProblemDefinition(pdef);
    planner->setup();
    planner->setOnline(true);  // stepped online from the first solve, as the episodes are
  }

  // Back to t = 0 and the scene's own start, with no graph.
  void resetStart() {
    dyn->reset();
    const scene::Scene& s = dyn->scene();
    ob::ScopedState<> start(si), goal(si);
    ompl_bridge::fromPosition(s.start, s.dimension(), start.get());
    ompl_bridge::fromPosition(s.goal, s.dimension(), goal.get());
    pdef->clearSolutionPaths();
    pdef->setStartAndGoalStates(start, goal, posh::util::kGoalThreshold);
  }

  // One solve, timed in CPU seconds of this thread (see threadSeconds). The LM stops on its own
  // tolerances; nothing else ends it.
  double timedSolve(ob::PlannerStatus* status = nullptr) {
    pdef->clearSolutionPaths();
    const double t0 = threadSeconds();
    const ob::PlannerStatus s = planner->solve(ob::plannerNonTerminatingCondition());
    const double t = threadSeconds() - t0;
    if (status) *status = s;
    return t;
  }

  // Executes one step of the last plan: the scene advances by dt, the new start is the planned
  // state at t = dt.
  void commitOneStep() {
    const double dt = dyn->scene().horizon.dt;
    const Eigen::VectorXd planned = planner->plannedStateAt(dt);
    const int d = dyn->scene().dimension();
    ob::ScopedState<> next(si);
    for (int a = 0; a < d; ++a) next[a] = planned[a];
    dyn->advance(dt);
    planner->commitStep(planned.head(d));
    pdef->clearStartStates();
    pdef->addStartState(next);
  }
};

// Where LM solves spent their wall time [us], as means over the solves added: the rest of a
// solve is graph building, path search and the OMPL adapter.
class LmPhases {
 public:
  void add(const solver::LevenbergMarquardtSummary& s) {
    pattern_ += s.time_pattern;
    linearize_ += s.time_linearize;
    analyze_ += s.time_analyze;
    factorize_ += s.time_factorize;
    solve_ += s.time_solve;
    evaluate_ += s.time_evaluate;
    total_ += s.time_total;
    iterations_ += s.iterations;
    ++solves_;
  }
  void report(benchmark::State& st) const {
    const double n = std::max(1, solves_);
    st.counters["lm_iterations"] = iterations_ / n;
    st.counters["pat_us"] = 1e6 * pattern_ / n;
    st.counters["lin_us"] = 1e6 * linearize_ / n;
    st.counters["ana_us"] = 1e6 * analyze_ / n;
    st.counters["fac_us"] = 1e6 * factorize_ / n;
    st.counters["sol_us"] = 1e6 * solve_ / n;
    st.counters["eval_us"] = 1e6 * evaluate_ / n;
    st.counters["lm_us"] = 1e6 * total_ / n;
  }

 private:
  double pattern_ = 0, linearize_ = 0, analyze_ = 0, factorize_ = 0, solve_ = 0, evaluate_ = 0,
         total_ = 0, iterations_ = 0;
  int solves_ = 0;
};

// The last solve's LM summary and status.
void reportSummary(benchmark::State& st, const planners::GraphPlanner& p, bool exact) {
  LmPhases phases;
  phases.add(p.lastSummary());
  phases.report(st);
  st.counters["lm_accepted"] = p.lastSummary().accepted_steps;
  st.counters["exact"] = exact ? 1.0 : 0.0;
}

// ---- (a) GPMP2 on multi_obstacle ---------------------------------------------------------------

void BM_Gpmp2MultiObstacle(benchmark::State& st) {
  Setup s("multi_obstacle", "GPMP2", {{"support_states", "20"}, {"check_inter", "5"}});
  Samples samples;
  ob::PlannerStatus status;
  for (auto _ : st) {
    s.planner->clear();
    const double t = s.timedSolve(&status);
    st.SetIterationTime(t);
    samples.add(t);
  }
  samples.report(st);
  reportSummary(st, *s.planner, status == ob::PlannerStatus::EXACT_SOLUTION);
  st.counters["cost"] = s.planner->trajectoryGraph()->best().cost;
}
BENCHMARK(BM_Gpmp2MultiObstacle)->UseManualTime()->Unit(benchmark::kMicrosecond);

// ---- (b) one LM iteration, 4 chains x 20 states ------------------------------------------------

// range(0): 0 = multi_obstacle (3 boxes), 1 = forest_01 (26 moving obstacles, at t = 0).
void BM_LmIteration(benchmark::State& st) {
  const std::string name = st.range(0) == 0 ? "multi_obstacle" : "forest_01";
  const auto sc = loadScene(name);
  const scene::DynamicScene dyn(sc);
  const scene::SceneDistance distance(dyn);
  graph::TrajectoryGraphSettings gs;
  gs.chains = 4;
  gs.interconnect_ratio = 0.5;
  gs.support_states = 20;
  gs.dt = sc->horizon.duration / gs.support_states;
  gs.check_inter = 5;
  gs.robot_radius = sc->robot.radius;
  gs.max_obstacles = static_cast<int>(sc->obstacles.size());
  gs.lm.record_history = false;
  graph::TrajectoryGraph g(gs, sc->dimension(), &distance);
  Eigen::VectorXd start = Eigen::VectorXd::Zero(2 * sc->dimension());
  start.head(sc->dimension()) = sc->start.head(sc->dimension());
  const Eigen::VectorXd goal = sc->goal.head(sc->dimension());
  g.build(start, goal, 0.0);
  g.optimize();  // pattern, analysis, and memory first-touched outside the timed loop
  double lin = 0, fact = 0, solve = 0, eval = 0, accepted = 0;
  for (auto _ : st) {
    // Exactly one step attempt from the current (converged, warm) values: linearise, damp,
    // factorise, solve, evaluate the trial point, and re-linearise if it is accepted. Restarting
    // from the initial values instead would need a rebuilt graph, whose fresh memory made the
    // first factorisation ~10x slower (page faults) than any later one.
    int calls = 0;
    const auto s = g.optimize([&calls] { return calls++ >= 1; });
    lin += s.time_linearize;
    fact += s.time_factorize;
    solve += s.time_solve;
    eval += s.time_evaluate;
    accepted += s.accepted_steps;
  }
  const double it = static_cast<double>(st.iterations());
  st.counters["linearize_us"] = 1e6 * lin / it;
  st.counters["factorize_us"] = 1e6 * fact / it;
  st.counters["solve_us"] = 1e6 * solve / it;
  st.counters["evaluate_us"] = 1e6 * eval / it;
  st.counters["accepted_fraction"] = accepted / static_cast<double>(st.iterations());
  st.counters["factors"] = static_cast<double>(g.problem().numFactors());
  st.counters["unknowns"] = static_cast<double>(g.problem().numVariables() * 2 * sc->dimension());
  st.SetLabel(name);
}
BENCHMARK(BM_LmIteration)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// ---- (c) GPMP2 vs support states ---------------------------------------------------------------

void BM_Gpmp2SupportStates(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  Setup s("multi_obstacle", "GPMP2", {{"support_states", std::to_string(n)}, {"check_inter", "5"}});
  Samples samples;
  double per_iteration = 0;
  ob::PlannerStatus status;
  for (auto _ : st) {
    s.planner->clear();
    const double t = s.timedSolve(&status);
    st.SetIterationTime(t);
    samples.add(t);
    per_iteration += t / std::max(1, s.planner->lastSummary().iterations);
  }
  samples.report(st);
  reportSummary(st, *s.planner, status == ob::PlannerStatus::EXACT_SOLUTION);
  st.counters["us_per_iteration"] = 1e6 * per_iteration / static_cast<double>(st.iterations());
  st.counters["support_states"] = n;
}
BENCHMARK(BM_Gpmp2SupportStates)
    ->Arg(10)
    ->Arg(20)
    ->Arg(40)
    ->Arg(80)
    ->Arg(160)
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond);

// ---- (d) POSH on the forests: first solve and one warm-started replan --------------------------

// The graph of the figures in docs/performance.md since 2026-12-15 (four chains on the former
// default ellipses, no class keeping), written out so that changes of the defaults do not move
// them.
const std::map<std::string, std::string> kPoshParams = {{"chains", "4"},
                                                        {"interconnect_ratio", "0.5"},
                                                        {"ellipse_ratio", "0.6"},
                                                        {"keep_classes", "0"}};

const char* const kPredictions[] = {"none", "constant_velocity", "oracle"};

// range(0): forest index 1..13, or 14 = all 13 scenes pooled (one solve of each per iteration);
// range(1): index into kPredictions.
// keep: class keeping on, with an attempt at every commit (regrow_period 1), so the replan
// includes the regrowth whenever the commit left fewer than N_I classes (counter grown_chains:
// chains grown per replan).
// lm: the LM damping (LmVariant).
// POSH on forest `index` (1..13), or on all 13 for 14.
std::vector<std::unique_ptr<Setup>> forestSetups(int index,
                                                 const std::map<std::string, std::string>& params) {
  std::vector<std::unique_ptr<Setup>> setups;
  const int first = index <= 13 ? index : 1, last = index <= 13 ? index : 13;
  for (int i = first; i <= last; ++i)
    setups.push_back(std::make_unique<Setup>(forestName(i), "POSH", params));
  return setups;
}

// The LM damping of a benchmark: the shipped one, the opt-in pair of "Replan damping", or
// lm_lambda_policy rejected_floor (docs/performance.md, "Rejected-damping floor").
enum class LmVariant { Shipped, Tuned, RejectedFloor };

void poshForest(benchmark::State& st, bool replan, bool keep = false,
                LmVariant lm = LmVariant::Shipped) {
  std::map<std::string, std::string> params = kPoshParams;
  params["prediction"] = kPredictions[st.range(1)];
  if (lm == LmVariant::Tuned) {
    params["lm_lambda_policy"] = "gain_ratio";
    params["lm_warm_damping"] = "1";
  } else if (lm == LmVariant::RejectedFloor) {
    params["lm_lambda_policy"] = "rejected_floor";
  }
  if (keep) {
    params["keep_classes"] = "1";
    params["regrow_period"] = "1";
  }
  int grown = 0;
  const auto setups = forestSetups(static_cast<int>(st.range(0)), params);
  Samples samples;
  int exact = 0, solves = 0;
  LmPhases phases;
  for (auto _ : st) {
    double total = 0;
    for (auto& s : setups) {
      s->planner->clear();
      s->resetStart();
      ob::PlannerStatus status;
      double t = s->timedSolve(&status);
      if (replan) {
        s->commitOneStep();
        t = s->timedSolve(&status);
        grown += s->planner->classStats().grown;
      }
      samples.add(t);
      total += t;
      exact += status == ob::PlannerStatus::EXACT_SOLUTION ? 1 : 0;
      ++solves;
      phases.add(s->planner->lastSummary());
    }
    st.SetIterationTime(total / static_cast<double>(setups.size()));
  }
  samples.report(st);
  st.counters["exact_fraction"] = static_cast<double>(exact) / std::max(1, solves);
  if (keep) st.counters["grown_chains"] = static_cast<double>(grown) / std::max(1, solves);
  phases.report(st);  // means per solve
  st.SetLabel((st.range(0) <= 13 ? forestName(static_cast<int>(st.range(0))) : "all forests") +
              std::string(", prediction ") + kPredictions[st.range(1)]);
}

// The variants' registrations: pooled forests with prediction none and constant_velocity, and
// one against eight chains.
void pooledNoneAndCv(benchmark::internal::Benchmark* b) {
  b->ArgsProduct({{14}, {0, 1}})->UseManualTime()->Unit(benchmark::kMillisecond);
}
void oneAndEightChains(benchmark::internal::Benchmark* b) {
  b->Arg(1)->Arg(8)->UseManualTime()->Unit(benchmark::kMillisecond);
}

void BM_PoshForestFirstSolve(benchmark::State& st) {
  poshForest(st, false);
}
void BM_PoshForestReplan(benchmark::State& st) {
  poshForest(st, true);
}
BENCHMARK(BM_PoshForestFirstSolve)
    ->ArgsProduct({benchmark::CreateDenseRange(1, 14, 1), {0, 1, 2}})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PoshForestReplan)
    ->ArgsProduct({benchmark::CreateDenseRange(1, 14, 1), {0, 1, 2}})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);
void BM_PoshForestReplanKeepClasses(benchmark::State& st) {
  poshForest(st, true, true);
}
BENCHMARK(BM_PoshForestReplanKeepClasses)->Apply(pooledNoneAndCv);

void BM_PoshForestFirstSolveTunedLm(benchmark::State& st) {
  poshForest(st, false, false, LmVariant::Tuned);
}
void BM_PoshForestReplanTunedLm(benchmark::State& st) {
  poshForest(st, true, false, LmVariant::Tuned);
}
void BM_PoshForestFirstSolveFloorLm(benchmark::State& st) {
  poshForest(st, false, false, LmVariant::RejectedFloor);
}
void BM_PoshForestReplanFloorLm(benchmark::State& st) {
  poshForest(st, true, false, LmVariant::RejectedFloor);
}
BENCHMARK(BM_PoshForestFirstSolveFloorLm)->Apply(pooledNoneAndCv);
BENCHMARK(BM_PoshForestReplanFloorLm)->Apply(pooledNoneAndCv);
BENCHMARK(BM_PoshForestFirstSolveTunedLm)->Apply(pooledNoneAndCv);
BENCHMARK(BM_PoshForestReplanTunedLm)->Apply(pooledNoneAndCv);

// ---- (e) POSH vs chains and vs layers ----------------------------------------------------------

void poshScaling(benchmark::State& st, const std::map<std::string, std::string>& params) {
  Setup s("forest_01", "POSH", params);
  Samples samples;
  ob::PlannerStatus status;
  for (auto _ : st) {
    s.planner->clear();
    s.resetStart();
    const double t = s.timedSolve(&status);
    st.SetIterationTime(t);
    samples.add(t);
  }
  samples.report(st);
  reportSummary(st, *s.planner, status == ob::PlannerStatus::EXACT_SOLUTION);
  st.counters["nodes"] =
      static_cast<double>(s.planner->trajectoryGraph()->topology().aliveNodeCount());
}

void BM_PoshChains(benchmark::State& st) {
  poshScaling(st, {{"chains", std::to_string(st.range(0))}, {"interconnect_ratio", "0.5"}});
}
BENCHMARK(BM_PoshChains)
    ->Arg(1)
    ->Arg(2)
    ->Arg(4)
    ->Arg(8)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);
void BM_PoshChainsTunedLm(benchmark::State& st) {
  poshScaling(st, {{"chains", std::to_string(st.range(0))},
                   {"interconnect_ratio", "0.5"},
                   {"lm_lambda_policy", "gain_ratio"}});
}
// The same over all 13 forests (one first solve of each per iteration; counters are means per
// solve): forest_01 alone is one problem, and its iteration counts are far from the pool's.
void poshChainsPooled(benchmark::State& st, std::map<std::string, std::string> params) {
  params["chains"] = std::to_string(st.range(0));
  params["interconnect_ratio"] = "0.5";
  const auto setups = forestSetups(14, params);
  Samples samples;
  LmPhases phases;
  for (auto _ : st) {
    double total = 0;
    for (auto& s : setups) {
      s->planner->clear();
      s->resetStart();
      const double t = s->timedSolve();
      samples.add(t);
      total += t;
      phases.add(s->planner->lastSummary());
    }
    st.SetIterationTime(total / static_cast<double>(setups.size()));
  }
  samples.report(st);
  phases.report(st);
}
void BM_PoshChainsPooled(benchmark::State& st) {
  poshChainsPooled(st, {});
}
void BM_PoshChainsPooledFloorLm(benchmark::State& st) {
  poshChainsPooled(st, {{"lm_lambda_policy", "rejected_floor"}});
}
BENCHMARK(BM_PoshChainsPooledFloorLm)->Apply(oneAndEightChains);
BENCHMARK(BM_PoshChainsPooled)
    ->Arg(1)
    ->Arg(2)
    ->Arg(4)
    ->Arg(8)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PoshChainsTunedLm)->Apply(oneAndEightChains);
void BM_PoshChainsFloorLm(benchmark::State& st) {
  poshScaling(st, {{"chains", std::to_string(st.range(0))},
                   {"interconnect_ratio", "0.5"},
                   {"lm_lambda_policy", "rejected_floor"}});
}
BENCHMARK(BM_PoshChainsFloorLm)->Apply(oneAndEightChains);

// Layers = support states over the scene's 30 s horizon (the default is the scene's 60).
void BM_PoshLayers(benchmark::State& st) {
  poshScaling(st, {{"chains", "4"},
                   {"interconnect_ratio", "0.5"},
                   {"support_states", std::to_string(st.range(0))}});
}
BENCHMARK(BM_PoshLayers)
    ->Arg(15)
    ->Arg(30)
    ->Arg(60)
    ->Arg(120)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

// ---- (f) ORCA, the reactive baseline ----------------------------------------------------------

void BM_OrcaCrowdStep(benchmark::State& st) {
  const auto sc = loadScene("tracks/building_recording");
  auto dyn = std::make_shared<scene::DynamicScene>(sc);
  const auto si = ompl_bridge::makeSpaceInformation(dyn);
  const auto planner = planners::allocatePlanner("ORCA", si);
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<> start(si), goal(si);
  ompl_bridge::fromPosition(sc->goal, 2, goal.get());
  pdef->setGoalState(goal);
  planner->setProblemDefinition(pdef);
  planner->setup();
  scene::SceneDistance distance(*dyn);
  std::vector<distance::ObstacleDistance> near;
  const int steps = sc->horizon.layers();
  Samples samples;
  double neighbours = 0.0;
  int solves = 0;
  for (auto _ : st) {
    double total = 0.0;
    dyn->reset();
    for (int k = 0; k < steps; ++k) {
      const double s = static_cast<double>(k) / steps;
      const scene::Vec3 p = sc->start + s * (sc->goal - sc->start);
      ompl_bridge::fromPosition(p, 2, start.get());
      pdef->clearStartStates();
      pdef->addStartState(start);
      pdef->clearSolutionPaths();
      const double t0 = threadSeconds();
      planner->solve(ob::PlannerTerminationCondition([] { return false; }));
      const double t = threadSeconds() - t0;
      samples.add(t);
      total += t;
      distance.distances(p, sc->robot.radius + 10.0, dyn->time(), near);
      neighbours += static_cast<double>(near.size());
      ++solves;
      dyn->advance(sc->horizon.dt);
    }
    // The whole recording per iteration (a mean per solve would ask Google Benchmark for
    // a hundred thousand iterations of it); the counters give the per-solve figures.
    st.SetIterationTime(total);
  }
  samples.report(st);
  st.counters["neighbours"] = neighbours / std::max(1, solves);
}
BENCHMARK(BM_OrcaCrowdStep)->UseManualTime()->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
