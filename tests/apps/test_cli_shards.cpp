// posh bench --shard K/N and posh bench merge: merged shards give the unsharded run's JSON
// (timing fields aside), and bad shard input stops with exit 2 and a message.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "CliRun.h"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

using posh::test::CliRun;
using posh::test::readFile;
using posh::test::runCli;

// The bench JSON without its timing fields (time_first_ms, time_step_ms, time_step_p95_ms, and
// the limit's and the episodes' wall times limit_ms and episode_ms).
std::string withoutTiming(const std::string& json) {
  return std::regex_replace(
      json, std::regex("\"(time_(first|step|step_p95)|limit|episode)_ms\": [^,}]*"), "");
}

class CliShards : public posh::test::CliFolderTest {
 protected:
  const std::string campaign_ =
      "bench --scenes scenes/multi_obstacle.yaml scenes/narrow_passage.yaml --planners "
      "POSH,GPMP2 --runs 2 --budget 0.5 --no-config --quiet --threads 2";
};

TEST_F(CliShards, MergedShardsEqualTheUnshardedRun) {
  ASSERT_EQ(cli(campaign_ + " --json " + path("whole.json")).exit_code, 0);
  std::string shards;
  for (int k = 0; k < 3; ++k) {
    const CliRun r = cli(campaign_ + " --shard " + std::to_string(k) + "/3 --json " +
                         path("s" + std::to_string(k) + ".json"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    // 8 episodes: shard 0 holds 0, 3, 6; shard 1 1, 4, 7; shard 2 2, 5.
    EXPECT_THAT(r.output, HasSubstr("shard " + std::to_string(k) + "/3: " + (k < 2 ? "3" : "2") +
                                    " of 8 episodes"));
    shards += " " + path("s" + std::to_string(k) + ".json");
  }
  const CliRun merged = cli("bench merge" + shards + " --json " + path("merged.json") +
                            " --markdown " + path("merged.md"));
  ASSERT_EQ(merged.exit_code, 0) << merged.output;
  EXPECT_THAT(merged.output, HasSubstr("merged 3 shard file(s), 8 episodes"));
  const std::string whole = readFile(dir_ / "whole.json");
  EXPECT_THAT(whole, HasSubstr("\"success_rate\""));
  EXPECT_EQ(withoutTiming(readFile(dir_ / "merged.json")), withoutTiming(whole));
  EXPECT_THAT(readFile(dir_ / "merged.md"), HasSubstr("| Success Rate (%) |"));

  // A missing shard, a shard twice, a file that is not a shard.
  const CliRun missing =
      cli("bench merge " + path("s0.json") + " " + path("s2.json") + " --json " + path("m.json"));
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_THAT(missing.output, HasSubstr("5 of 8 episodes: 3 missing, the first is episode 1"));
  const CliRun twice =
      cli("bench merge" + shards + " " + path("s1.json") + " --json " + path("m.json"));
  EXPECT_EQ(twice.exit_code, 2);
  EXPECT_THAT(twice.output, HasSubstr("is also in " + path("s1.json")));
  const CliRun plain = cli("bench merge " + path("whole.json") + " --json " + path("m.json"));
  EXPECT_EQ(plain.exit_code, 2);
  EXPECT_THAT(plain.output, HasSubstr(path("whole.json") + ": not a shard file"));
}

TEST_F(CliShards, BadShardOptionsAreUsageErrors) {
  const std::pair<std::string, std::string> cases[] = {
      {" --shard 2/2 --json " + path("x.json"), "--shard K/N needs 0 <= K < N"},
      {" --shard 1 --json " + path("x.json"), "--shard must be K/N"},
      {" --shard 0/2", "--shard needs --json FILE"},
      {" --shard 0/2 --json " + path("x.json") + " --markdown " + path("x.md"),
       "--shard writes only --json"},
  };
  for (const auto& [args, message] : cases) {
    SCOPED_TRACE(args);
    const CliRun r = cli(campaign_ + args);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_THAT(r.output, HasSubstr("posh bench: " + message));
  }
  const CliRun none = cli("bench merge --json " + path("m.json"));
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_THAT(none.output, HasSubstr("posh bench merge: merge needs the shard files"));
  const CliRun unreadable = cli("bench merge " + path("nope.json") + " --json " + path("m.json"));
  EXPECT_EQ(unreadable.exit_code, 2);
  EXPECT_THAT(unreadable.output, HasSubstr("cannot read " + path("nope.json")));
}

}  // namespace
