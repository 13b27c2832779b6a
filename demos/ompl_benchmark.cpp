// POSH in OMPL's own benchmarking tool, next to an OMPL planner, on a static scene.
//
//   demo_ompl_benchmark [SCENE.yaml] [LOG_FILE] [RUNS] [TIME_LIMIT_S]
//     SCENE.yaml    default: the committed scenes/multi_obstacle.yaml
//     LOG_FILE      default: ./posh_benchmark.log
//     RUNS          runs per planner, default 3
//     TIME_LIMIT_S  time limit per run [s], default 0.5
//
// The log file is OMPL's benchmark log format; turn it into an SQLite database (and plots) with
//   ompl_benchmark_statistics posh_benchmark.log -d posh_benchmark.db
// and explore it at plannerarena.org.
//
// Note: ompl::tools::Benchmark calls clear() on each planner before every run, so every POSH run
// builds and optimises its graph from scratch (a one-shot planning benchmark, not an online one).

#include <cstdlib>
#include <iostream>
#include <memory>
#include <string>

#include <ompl/base/ScopedState.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/tools/benchmark/Benchmark.h>
#include <ompl/util/Console.h>

#include "posh/ompl_bridge/OmplScene.h"
#include "posh/planners/PlannerRegistry.h"
#include "posh/scene/SceneLoader.h"
#include "posh/util/Limits.h"

// The committed scenes; CMakeLists.txt defines this for the demos. A copy built elsewhere falls
// back to ./scenes, or uses ${POSH_SCENES_DIR} from find_package(posh) (the installed scenes).
#ifndef POSH_SCENES_DIR
#define POSH_SCENES_DIR "scenes"
#endif

namespace ob = ompl::base;
namespace og = ompl::geometric;
namespace ot = ompl::tools;

int main(int argc, char** argv) {
  const std::string scene_file =
      argc > 1 ? argv[1] : std::string(POSH_SCENES_DIR) + "/multi_obstacle.yaml";
  const std::string log_file = argc > 2 ? argv[2] : "posh_benchmark.log";
  const int runs = argc > 3 ? std::atoi(argv[3]) : 3;
  const double time_limit = argc > 4 ? std::atof(argv[4]) : 0.5;
  if (runs < 1 || !(time_limit > 0.0)) {
    std::cerr << "usage: demo_ompl_benchmark [SCENE.yaml] [LOG_FILE] [RUNS>=1] [TIME_LIMIT_S>0]\n";
    return 2;
  }
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);

  std::shared_ptr<const posh::scene::Scene> scene;
  try {
    scene = std::make_shared<const posh::scene::Scene>(posh::scene::loadScene(scene_file));
  } catch (const posh::scene::SceneError& e) {
    std::cerr << "error " << e.what() << "\n";
    return 2;
  }
  if (scene->movingObstacleCount() > 0) {
    // Benchmark runs every planner at the scene's time 0; moving obstacles would simply be
    // frozen there. Say so instead of silently benchmarking a different problem.
    std::cout << "note: " << scene->name << " has moving obstacles; benchmarking the t = 0 "
              << "snapshot\n";
  }
  std::cout << posh::scene::describe(*scene) << "\n";

  // The same set-up as demos/simple_setup.cpp: a SimpleSetup over the scene's SpaceInformation.
  auto dynamic_scene = std::make_shared<posh::scene::DynamicScene>(scene);
  ob::SpaceInformationPtr si = posh::ompl_bridge::makeSpaceInformation(dynamic_scene);
  og::SimpleSetup setup(si);
  ob::ScopedState<> start(si), goal(si);
  posh::ompl_bridge::fromPosition(scene->start, scene->dimension(), start.get());
  posh::ompl_bridge::fromPosition(scene->goal, scene->dimension(), goal.get());
  setup.setStartAndGoalStates(start, goal, posh::util::kGoalThreshold);

  ot::Benchmark benchmark(setup, "posh_" + scene->name);
  benchmark.addExperimentParameter("scene", "STRING", scene->name);

  // Planners by name. A planner object (allocatePlanner) is reused across runs; an allocator
  // (plannerAllocator) makes a fresh planner for every run. Both work with Benchmark.
  ob::PlannerPtr posh_planner = posh::planners::allocatePlanner("POSH", si);
  posh_planner->params().setParam("chains", "4");
  posh_planner->params().setParam("interconnect_ratio", "0.5");
  benchmark.addPlanner(posh_planner);
  benchmark.addPlannerAllocator(posh::planners::plannerAllocator("RRTXstatic"));

  ot::Benchmark::Request request;
  request.maxTime = time_limit;  // [s] per run
  request.maxMem = 2048.0;       // [MB]
  request.runCount = static_cast<unsigned int>(runs);
  request.displayProgress = false;
  request.simplify = false;  // report the paths as the planners return them
  // Benchmark otherwise copies its console output into ompl_<host>_<date>.console in the
  // working directory; the log file and the summary below hold everything of it.
  request.saveConsoleOutput = false;
  benchmark.benchmark(request);

  if (!benchmark.saveResultsToFile(log_file.c_str())) {
    std::cerr << "could not write " << log_file << "\n";
    return 1;
  }

  // A short summary from the in-memory results (the log file has every property per run).
  const ot::Benchmark::CompleteExperiment& experiment = benchmark.getRecordedExperimentData();
  for (const auto& planner : experiment.planners) {
    int solved = 0;
    double time_sum = 0.0;
    for (const auto& run : planner.runs) {
      auto solvedIt = run.find("solved BOOLEAN");
      auto timeIt = run.find("time REAL");
      if (solvedIt != run.end() && solvedIt->second == "1") ++solved;
      if (timeIt != run.end()) time_sum += std::atof(timeIt->second.c_str());
    }
    const std::size_t n = planner.runs.size();
    std::cout << planner.name << ": solved " << solved << "/" << n << ", mean time "
              << (n > 0 ? time_sum / static_cast<double>(n) : 0.0) << " s\n";
  }
  std::cout << "log: " << log_file << " (read it with ompl_benchmark_statistics)\n";
  return 0;
}
