// Class keeping through forest episodes (graph::ClassKeeper, issue 13): with keep_classes the
// graph keeps at least min(N_I, classes available) distinct homotopy classes at every step,
// while the paper's graph (keep_classes = 0) thins out to fewer classes by the end.
//
// "Available" at a step is ClassStats::available: the classes that survived the commit plus
// the new classes the regrowth's candidates found room for (the distinct new signatures, within
// the cap of N_I chains); at a step without an attempt it is the surviving count. Late in an
// episode, with the goal near and no obstacle in between, there is only one class to find.
#include <gtest/gtest.h>

#include <algorithm>

#include <ompl/util/Console.h>

#include "TestTime.h"
#include "posh/online/Episode.h"
#include "posh/scene/SceneLoader.h"

using posh::online::EpisodeOptions;
using posh::online::EpisodeResult;

namespace {

constexpr int kChains = 4;  // N_I, the planner default

EpisodeResult forestEpisode(bool keep, std::uint64_t run) {
  static const auto scene = std::make_shared<const posh::scene::Scene>(
      posh::scene::loadScene(std::string(POSH_SOURCE_DIR) + "/scenes/forest_01.yaml"));
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  EpisodeOptions o;
  o.planner = "POSH";
  o.run = run;
  // A budget the solves never reach: LM stops on its tolerances, so the episode does not depend
  // on the machine's load (scaled, so that a sanitizer build does not reach it either).
  o.budget = posh::test::planningBudget(5.0);
  o.parameters = {{"prediction", "constant_velocity"},
                  {"chains", std::to_string(kChains)},
                  // Ellipses wide enough that the N_I initial chains lie in N_I classes here.
                  {"ellipse_ratio", "0.6"},
                  {"keep_classes", keep ? "1" : "0"},
                  // The paper's time model and initialisation: a graph spanning the 60 steps
                  // (with arrival = earliest it reaches the goal in about half of them and then
                  // holds), and the half-ellipses themselves as the chains.
                  {"arrival", "fixed"},
                  {"space_time_seeds", "0"},
                  // Class keeping alone: the class hysteresis (switch_margin) keeps the chains
                  // its committed path runs along, which leaves less room for regrowth.
                  {"switch_margin", "0"}};
  return posh::online::runEpisode(scene, o);
}

// Mean class count over the steps [from, to) that have one.
double meanClasses(const EpisodeResult& r, std::size_t from, std::size_t to) {
  double sum = 0.0;
  int n = 0;
  for (std::size_t k = from; k < to && k < r.steps.size(); ++k) {
    if (r.steps[k].classes < 0) continue;
    sum += r.steps[k].classes;
    ++n;
  }
  return n > 0 ? sum / n : 0.0;
}

}  // namespace

TEST(ClassKeeping, ForestEpisodesKeepTheAvailableClassesWhileThePaperModeCollapses) {
  for (const std::uint64_t run : {0u, 1u}) {
    SCOPED_TRACE("run " + std::to_string(run));
    const EpisodeResult kept = forestEpisode(true, run);
    const EpisodeResult paper = forestEpisode(false, run);
    ASSERT_EQ(kept.steps.size(), 60u);
    ASSERT_EQ(paper.steps.size(), 60u);
    int grown = 0;
    for (std::size_t k = 0; k < kept.steps.size(); ++k) {
      const auto& st = kept.steps[k];
      grown += st.chains_grown;
      if (st.classes < 0) continue;  // the root at the goal
      EXPECT_GE(st.classes, std::min(kChains, st.classes_available)) << "step " << k;
      EXPECT_GE(st.classes_available, 1) << "step " << k;
      EXPECT_LE(st.classes, 2 * kChains) << "step " << k;
    }
    EXPECT_GT(grown, 0);
    for (const auto& st : paper.steps) EXPECT_EQ(st.chains_grown, 0);
    // The paper's graph starts with N_I chains and ends with one class in the last third; the
    // kept graph has more classes there.
    EXPECT_EQ(paper.steps.front().classes, kChains);
    const double paper_late = meanClasses(paper, 30, 50);
    const double kept_late = meanClasses(kept, 30, 50);
    EXPECT_LT(paper_late, meanClasses(paper, 0, 10));
    EXPECT_GT(kept_late, paper_late + 0.5);
    EXPECT_GE(kept_late, 2.0);
  }
}
