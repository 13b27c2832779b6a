// Benchmark shards (posh/bench/Shards.h): shards of a campaign merge into the unsharded run.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <ompl/util/Console.h>

#include "posh/bench/Benchmark.h"
#include "posh/bench/Shards.h"
#include "posh/scene/SceneLoader.h"

namespace {

using namespace posh;

[[maybe_unused]] const bool kQuietOmpl = (ompl::msg::setLogLevel(ompl::msg::LOG_ERROR), true);

bench::BenchOptions smallCampaign() {
  bench::BenchOptions o;
  o.scenes = {std::make_shared<const scene::Scene>(
      scene::loadScene(std::string(POSH_SOURCE_DIR) + "/scenes/multi_obstacle.yaml"))};
  o.planners = {"POSH", "GPMP2"};
  o.runs = 3;
  o.first_run = 5;
  o.threads = 2;
  o.budget = 0.5;  // far above these planners' step times here: results do not depend on load
  return o;
}

bool same(double a, double b) {
  return a == b || (std::isnan(a) && std::isnan(b));
}

// Everything but the timing fields.
void expectSameOutcome(const bench::EpisodeOutcome& a, const bench::EpisodeOutcome& b) {
  EXPECT_EQ(a.scene, b.scene);
  EXPECT_EQ(a.planner, b.planner);
  EXPECT_EQ(a.run, b.run);
  const auto &x = a.metrics, &y = b.metrics;
  EXPECT_EQ(x.success, y.success);
  EXPECT_EQ(x.collided, y.collided);
  EXPECT_EQ(x.reached_goal, y.reached_goal);
  EXPECT_EQ(x.homotopy_switches, y.homotopy_switches);
  EXPECT_EQ(x.infeasible_steps, y.infeasible_steps);
  EXPECT_EQ(x.steps, y.steps);
  EXPECT_TRUE(same(x.collision_intensity, y.collision_intensity));
  EXPECT_TRUE(same(x.distance, y.distance));
  EXPECT_TRUE(same(x.time_to_goal, y.time_to_goal));
  EXPECT_TRUE(same(x.min_clearance, y.min_clearance));
  EXPECT_TRUE(same(x.final_goal_distance, y.final_goal_distance));
  EXPECT_EQ(x.step_times_ms.size(), y.step_times_ms.size());
}

TEST(Shards, ParseShard) {
  EXPECT_EQ(bench::parseShard("2/5").index, 2u);
  EXPECT_EQ(bench::parseShard("2/5").count, 5u);
  for (const char* bad : {"5/5", "1/0", "-1/3", "1", "a/b", "1/2/3", " 1/2", "1/99999999"}) {
    EXPECT_THROW(bench::parseShard(bad), bench::BenchError) << bad;
  }
}

TEST(Shards, MergedShardsEqualTheUnshardedRun) {
  const bench::BenchResult whole = bench::runBenchmark(smallCampaign());
  std::vector<bench::ShardText> texts;
  std::vector<bench::BenchResult> shards;
  for (std::size_t k = 0; k < 4; ++k) {  // 6 episodes in 4 shards: sizes 2, 2, 1, 1
    bench::BenchOptions o = smallCampaign();
    o.shard_index = k;
    o.shard_count = 4;
    shards.push_back(bench::runBenchmark(o));
    texts.push_back({"shard" + std::to_string(k), bench::toShardJson(shards.back())});
  }
  // Merged in another order than written.
  std::swap(texts[0], texts[3]);
  const bench::BenchResult merged = bench::mergeShards(texts);
  ASSERT_EQ(merged.episodes.size(), whole.episodes.size());
  EXPECT_EQ(merged.runs, whole.runs);
  EXPECT_EQ(merged.first_run, whole.first_run);
  EXPECT_EQ(merged.scenes, whole.scenes);
  ASSERT_EQ(merged.planners.size(), whole.planners.size());
  for (std::size_t i = 0; i < whole.episodes.size(); ++i) {
    SCOPED_TRACE("episode " + std::to_string(i));
    expectSameOutcome(merged.episodes[i], whole.episodes[i]);
    // The file keeps every double of its shard exactly, step times included.
    const bench::EpisodeOutcome& own = shards[i % 4].episodes[i];
    EXPECT_EQ(merged.episodes[i].metrics.step_times_ms, own.metrics.step_times_ms);
    EXPECT_EQ(merged.episodes[i].metrics.time_first_ms, own.metrics.time_first_ms);
    EXPECT_EQ(merged.episodes[i].wall_seconds, own.wall_seconds);
  }
  const auto a = bench::perScene(merged), b = bench::perScene(whole);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].success_rate, b[i].success_rate);
    EXPECT_EQ(a[i].distance, b[i].distance);
    EXPECT_EQ(a[i].homotopy_switches, b[i].homotopy_switches);
  }
}

TEST(Shards, MergeRejectsMissingDuplicateAndForeignShards) {
  std::vector<bench::ShardText> texts;
  for (std::size_t k = 0; k < 2; ++k) {
    bench::BenchOptions o = smallCampaign();
    o.shard_index = k;
    o.shard_count = 2;
    texts.push_back({"s" + std::to_string(k), bench::toShardJson(bench::runBenchmark(o))});
  }
  const auto message = [](const std::vector<bench::ShardText>& t) {
    try {
      bench::mergeShards(t);
    } catch (const bench::BenchError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message({texts[0]}).find("3 of 6 episodes: 3 missing, the first is episode 1"),
            std::string::npos);
  EXPECT_NE(message({texts[0], texts[1], texts[0]}).find("s0:"), std::string::npos);
  EXPECT_NE(message({texts[0], texts[1], texts[0]}).find("is also in s0"), std::string::npos);
  bench::BenchOptions other = smallCampaign();
  other.runs = 2;
  const bench::ShardText foreign{"other", bench::toShardJson(bench::runBenchmark(other))};
  EXPECT_NE(message({texts[0], foreign}).find("other: another campaign than s0 (runs 2 vs 3)"),
            std::string::npos);
  EXPECT_NE(message({{"bad", "{\"runs_per_scene\": 3}"}}).find("bad: not a shard file"),
            std::string::npos);
  EXPECT_NE(message({{"broken", "{\"posh_bench_shard\": 1, \"runs\": [}"}}).find("broken:1:"),
            std::string::npos);
  std::string tampered = texts[0].text;
  tampered.replace(tampered.find("\"run\": 5"), 8, "\"run\": 6");
  EXPECT_NE(
      message({{"t", tampered}, texts[1]}).find("episode 0 should be multi_obstacle POSH run 5"),
      std::string::npos);
}

TEST(Shards, NonFiniteMetricsSurviveTheFile) {
  bench::BenchOptions o = smallCampaign();
  o.planners = {"GPMP2"};
  o.runs = 1;
  bench::BenchResult r = bench::runBenchmark(o);
  r.episodes[0].metrics.time_to_goal = std::numeric_limits<double>::quiet_NaN();
  r.episodes[0].metrics.min_clearance = std::numeric_limits<double>::infinity();
  r.episodes[0].metrics.distance = -std::numeric_limits<double>::infinity();
  const bench::BenchResult back = bench::mergeShards({{"r", bench::toShardJson(r)}});
  EXPECT_TRUE(std::isnan(back.episodes[0].metrics.time_to_goal));
  EXPECT_EQ(back.episodes[0].metrics.min_clearance, std::numeric_limits<double>::infinity());
  EXPECT_EQ(back.episodes[0].metrics.distance, -std::numeric_limits<double>::infinity());
}

}  // namespace
