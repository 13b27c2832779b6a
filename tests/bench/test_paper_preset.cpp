// The paper's protocol as a preset (config/paper.yaml, docs/benchmarks.md "The paper's
// protocol"): the committed narrow passage under it keeps the paper's contrast. The test reads
// the committed file itself, so a change to it that loses the contrast fails here. The forests'
// order needs 260 episodes per planner to show (about a minute): scripts/check_paper_preset.sh.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include <ompl/util/Console.h>

#include "TestTime.h"
#include "posh/bench/BenchConfig.h"
#include "posh/bench/Benchmark.h"
#include "posh/scene/SceneLoader.h"

namespace {

using namespace posh;

const std::string kSource = POSH_SOURCE_DIR;

bench::BenchOptions paperOptions(const std::vector<std::string>& scene_files, int runs) {
  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
  bench::BenchOptions o;
  for (const auto& f : scene_files) {
    o.scenes.push_back(std::make_shared<const scene::Scene>(scene::loadScene(f)));
  }
  o.planners = {"POSH", "GPMP2", "GPMPGraph"};
  o.runs = runs;
  o.first_run = 0;
  o.threads = 1;
  o.budget = test::planningBudget(0.5);  // posh bench's default budget per step
  o.limit = false;                       // the contrast is about the planners, not the limit
  o.config = bench::loadBenchConfig(kSource + "/config/paper.yaml");
  return o;
}

int successes(const bench::BenchResult& r, std::size_t planner) {
  std::vector<std::size_t> scenes(r.scenes.size());
  for (std::size_t s = 0; s < scenes.size(); ++s) scenes[s] = s;
  return bench::aggregate(r, planner, scenes, "all").successes;
}

TEST(PaperPreset, HoldsThePapersView) {
  auto o = paperOptions({}, 1);
  const auto specs = bench::resolvePlanners(o);
  ASSERT_EQ(specs.size(), 3u);
  for (const auto& spec : specs) {
    // The paper plans against the obstacles where they are now and follows its plan.
    EXPECT_EQ(spec.settings.at("prediction"), "none") << spec.label;
    EXPECT_EQ(spec.settings.at("fallback"), "none") << spec.label;
    // Its graph reaches the goal at the horizon, its chains start on half-ellipses.
    EXPECT_EQ(spec.settings.at("arrival"), "fixed") << spec.label;
    if (spec.label != "GPMP2") {
      EXPECT_EQ(spec.settings.at("space_time_seeds"), "0") << spec.label;
    }
  }
  // POSH as published: no class regrowth, always the cheapest path, the paper's N_I = 4.
  EXPECT_EQ(specs[0].settings.at("keep_classes"), "0");
  EXPECT_EQ(std::stod(specs[0].settings.at("switch_margin")), 0.0);
  EXPECT_EQ(specs[0].settings.at("chains"), "4");
  // One value of every shared setting for all three (the paper keeps epsilon and sigma_obs
  // equal across algorithms).
  for (const auto& [key, setting] : o.config.shared) {
    for (const auto& spec : specs) {
      EXPECT_EQ(spec.settings.at(key), specs[0].settings.at(key)) << key << " " << spec.label;
    }
  }
}

// Issue 21 item 6, exactly the target command's episodes (runs 0-19):
//   posh bench --config config/paper.yaml --scenes scenes/narrow_passage.yaml
//              --planners POSH,GPMP2,GPMPGraph --runs 20
// The 60 episodes take under a second.
TEST(PaperPreset, NarrowPassageIsSolvedByPoshOnly) {
  const auto r = bench::runBenchmark(paperOptions({kSource + "/scenes/narrow_passage.yaml"}, 20));
  EXPECT_EQ(successes(r, 0), 20) << "POSH";
  EXPECT_LE(successes(r, 1), 4) << "GPMP2";
  EXPECT_LE(successes(r, 2), 4) << "GPMPGraph";
}

}  // namespace
