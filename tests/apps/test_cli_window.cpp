// posh scene window: one window of a recording as its own scene file, the same world as the
// benchmark's window of that name (so that a table's row can be run and looked at alone).

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <regex>
#include <string>

#include "CliRun.h"

namespace {

namespace fs = std::filesystem;
using posh::test::readFile;
using posh::test::runCli;
using ::testing::HasSubstr;

// Its folder is elsewhere than the recording's: the map reference must be rewritten.
using CliWindow = posh::test::CliFolderTest;

// The first number after "KEY": in a JSON text.
double jsonNumber(const std::string& json, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(json, m, std::regex("\"" + key + "\": ?(-?[0-9.eE+-]+)"))) return -1e300;
  return std::stod(m[1].str());
}

TEST_F(CliWindow, RunsTheWorldOfTheBenchmarksWindow) {
  const std::string recording = "scenes/tracks/building_recording.yaml";
  const auto cut =
      cli("scene window " + recording + " --length 25 --index 3 --output " + path("w3.yaml"));
  ASSERT_EQ(cut.exit_code, 0) << cut.output;
  EXPECT_THAT(readFile(dir_ / "w3.yaml"), HasSubstr("name: building_recording_w003"));
  const auto run = cli("run " + path("w3.yaml") + " --planner GPMP2 --json " + path("run.json"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto bench = cli("bench --scenes " + recording +
                         " --windows 25 --planners GPMP2 --runs 1 --threads 2 --no-config "
                         "--no-limit --quiet --json " +
                         path("bench.json"));
  ASSERT_EQ(bench.exit_code, 0) << bench.output;
  // The bench JSON's result for window 3: the object that names it.
  const std::string all = readFile(dir_ / "bench.json");
  const std::size_t at = all.find("\"scene\": \"building_recording_w003\"");
  ASSERT_NE(at, std::string::npos) << all;
  const std::string row = all.substr(at, all.find('}', at) - at);
  const std::string episode = readFile(dir_ / "run.json");
  // The bench writes 8 decimals, the episode JSON all of them.
  EXPECT_NEAR(jsonNumber(episode, "distance"), jsonNumber(row, "distance"), 1e-7);
  EXPECT_DOUBLE_EQ(jsonNumber(episode, "homotopy_switches"), jsonNumber(row, "homotopy_switches"));
}

TEST_F(CliWindow, BadRequestsNameTheProblem) {
  const std::string recording = "scenes/tracks/building_recording.yaml";
  const auto past = cli("scene window " + recording + " --length 25 --index 30");
  EXPECT_EQ(past.exit_code, 2);
  EXPECT_THAT(past.output, HasSubstr("--index 30 is past the last window (7 windows of 25 s"));
  const auto no_tracks = cli("scene window scenes/narrow_passage.yaml --length 25 --index 0");
  EXPECT_EQ(no_tracks.exit_code, 2);
  EXPECT_THAT(no_tracks.output, HasSubstr("no recorded tracks longer than 25 s"));
  const auto no_index = cli("scene window " + recording + " --length 25");
  EXPECT_EQ(no_index.exit_code, 2);
  EXPECT_THAT(no_index.output, HasSubstr("window needs --index K"));
  const auto bad_length = cli("scene window " + recording + " --length -1 --index 0");
  EXPECT_EQ(bad_length.exit_code, 2);
}

}  // namespace
