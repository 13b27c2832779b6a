// The posh tool on bad input: unknown options are named as unknown, scenes outside the numeric
// range (SceneLimits.h) stop at load time with one error and exit 2, never a hang, a NaN result
// or one error per step.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "TestTime.h"
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

struct Result {
  int exit_code = -1;
  std::string output;  // stdout and stderr
  double seconds = 0.0;
};

Result runPosh(const std::string& arguments) {
  char pattern[] = "/tmp/posh_cli_test_XXXXXX";
  const int fd = mkstemp(pattern);
  if (fd >= 0) close(fd);
  const std::string cmd = std::string("cd ") + POSH_SOURCE_DIR + " && " + POSH_CLI + " " +
                          arguments + " > " + pattern + " 2>&1";
  const auto t0 = std::chrono::steady_clock::now();
  const int status = std::system(cmd.c_str());
  Result r;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::ifstream in(pattern);
  std::ostringstream s;
  s << in.rdbuf();
  r.output = s.str();
  std::remove(pattern);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

class TempScene {
 public:
  explicit TempScene(const std::string& text) {
    char pattern[] = "/tmp/posh_cli_scene_XXXXXX";
    const int fd = mkstemp(pattern);
    if (fd >= 0) close(fd);
    path_ = pattern;
    std::ofstream(path_) << text;
  }
  ~TempScene() { std::remove(path_.c_str()); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

std::string scene(const std::string& workspace, const std::string& start, const std::string& goal,
                  const std::string& horizon, const std::string& obstacles = "") {
  return "name: cli_case\nworkspace: " + workspace + "\nrobot: {radius: 0.5}\nstart: " + start +
         "\ngoal: " + goal + "\nhorizon: " + horizon + "\nobstacles:\n" + obstacles;
}

TEST(CliOptions, UnknownLastOptionIsNamedUnknown) {
  for (const std::string& args :
       {std::string("plan scenes/narrow_passage.yaml --frobnicate"),
        std::string("run scenes/narrow_passage.yaml --frobnicate"),
        std::string("bench --scenes scenes/narrow_passage.yaml --frobnicate"),
        std::string("scene draw scenes/narrow_passage.yaml --frobnicate"),
        std::string("scene forest --seed 1 --frobnicate"),
        std::string("scene passage --seed 1 --frobnicate"),
        std::string("scene import-tracks tracks.txt --frobnicate"),
        std::string("params --frobnicate")}) {
    SCOPED_TRACE(args);
    const Result r = runPosh(args);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_THAT(r.output, HasSubstr("unknown option --frobnicate"));
    EXPECT_THAT(r.output, Not(HasSubstr("needs a value")));
  }
  // A known option without its value still says so.
  const Result r = runPosh("plan scenes/narrow_passage.yaml --planner");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("option --planner needs a value"));
  const Result start = runPosh("scene import-tracks tracks.txt --fps 10 --start 1");
  EXPECT_EQ(start.exit_code, 2);
  EXPECT_THAT(start.output, HasSubstr("option --start needs 2 values"));
}

// The options of `posh bench --help`'s usage lines, with whether each takes a value: "[--runs N]"
// does, "[--quiet]" does not.
std::vector<std::pair<std::string, bool>> benchUsageOptions(const std::string& help) {
  std::vector<std::pair<std::string, bool>> out;
  std::istringstream in(help);
  std::string line;
  while (std::getline(in, line)) {
    const bool usage_line = line.rfind("usage:", 0) == 0 ||
                            (!out.empty() && line.find_first_not_of(' ') != std::string::npos &&
                             line[line.find_first_not_of(' ')] == '[');
    if (!usage_line) {
      if (!out.empty()) break;  // the usage block is over
      continue;
    }
    for (std::size_t at = line.find("--"); at != std::string::npos; at = line.find("--", at + 2)) {
      std::size_t end = at + 2;
      while (end < line.size() &&
             (std::isalnum(static_cast<unsigned char>(line[end])) || line[end] == '-'))
        ++end;
      const bool takes_value = end + 1 < line.size() && line[end] == ' ' &&
                               std::isalpha(static_cast<unsigned char>(line[end + 1]));
      out.emplace_back(line.substr(at, end - at), takes_value);
    }
  }
  return out;
}

// Every option `posh bench --help` lists is one bench parses (a hand-written list once left out
// --family, --seeds, --windows and --window-step): an option that takes a value, given last
// without one, says it needs a value; a flag is accepted and the command stops at the invalid
// --runs after it. An option the parser does not know says "unknown option" in both cases.
TEST(CliOptions, BenchParsesEveryOptionItsHelpLists) {
  const Result help = runPosh("bench --help");
  ASSERT_EQ(help.exit_code, 0) << help.output;
  const auto options = benchUsageOptions(help.output);
  // The parser of the help itself: 19 options in the usage lines when this test was written.
  ASSERT_GE(options.size(), 15u) << help.output;
  // Each option the description list below the usage explains ("  --runs  Monte-Carlo ...") is
  // in the usage lines too.
  std::istringstream in(help.output);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("  --", 0) != 0) continue;
    const std::string described = line.substr(2, line.find(' ', 2) - 2);
    EXPECT_TRUE(std::any_of(options.begin(), options.end(),
                            [&](const auto& o) { return o.first == described; }))
        << described << " is described but not in the usage lines";
  }
  int flags = 0;
  for (const auto& [option, takes_value] : options) {
    SCOPED_TRACE(option + (takes_value ? " VALUE" : ""));
    const Result r = runPosh("bench " + option + (takes_value ? "" : " --runs 0"));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_THAT(r.output, Not(HasSubstr("unknown option")));
    if (takes_value) {
      EXPECT_THAT(r.output, HasSubstr("posh bench: "));
      EXPECT_THAT(r.output, HasSubstr(option + " needs ")) << r.output;
    } else {
      ++flags;
      EXPECT_THAT(r.output, HasSubstr("posh bench: --runs must be in")) << r.output;
    }
  }
  EXPECT_GE(flags, 3);  // --no-config, --quiet, --verbose
  // The check can tell: an option bench does not know is named unknown.
  EXPECT_THAT(runPosh("bench --frobnicate --runs 0").output, HasSubstr("unknown option"));
}

// Options with invalid values stop each command at its own message before any episode runs.
TEST(CliOptions, BenchRejectsInvalidValuesWithTheirOwnMessage) {
  const std::pair<std::string, std::string> cases[] = {
      {"--family nope", "unknown --family 'nope'"},
      {"--seeds 5", "--seeds must be A:B, got '5'"},
      {"--windows 0", "--windows must be > 0"},
      {"--window-step 0", "--window-step must be > 0"},
      {"--runs 0", "--runs must be in [1, 100000]"},
      {"--scenes", "--scenes needs at least one FILE"},
      {"stray", "unexpected argument 'stray'"},
  };
  for (const auto& [args, message] : cases) {
    SCOPED_TRACE(args);
    const Result r = runPosh("bench " + args);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_THAT(r.output, HasSubstr("posh bench: " + message));
    EXPECT_THAT(r.output, Not(HasSubstr("unknown option")));
  }
}

// A time limit past what a clock time point holds used to be "already expired": `plan
// --time-limit 1e300` returned at once with no path and exit 1. Every command bounds it the same.
TEST(CliOptions, TimeLimitsAreBoundedByOneRange) {
  for (const std::string& args :
       {std::string("plan scenes/narrow_passage.yaml --time-limit 1e300"),
        std::string("run scenes/narrow_passage.yaml --budget 1e300"),
        std::string("bench --scenes scenes/narrow_passage.yaml --budget 1e300"),
        std::string("plan scenes/narrow_passage.yaml --time-limit 0"),
        std::string("run scenes/narrow_passage.yaml --budget -1")}) {
    SCOPED_TRACE(args);
    const Result r = runPosh(args);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_THAT(r.output, HasSubstr("must be in (0, 86400] s"));
  }
}

// An output file in a folder that does not exist: refused before the work, not after it (plan
// and run used to print their whole result and then fail with "cannot write").
TEST(CliOptions, OutputFoldersAreCheckedBeforeTheWork) {
  for (const std::string& args :
       {std::string("plan scenes/narrow_passage.yaml --svg /nonexistent_posh_dir/p.svg"),
        std::string("plan scenes/narrow_passage.yaml --json /nonexistent_posh_dir/p.json"),
        std::string("run scenes/narrow_passage.yaml --svg /nonexistent_posh_dir/r.svg"),
        std::string("run scenes/narrow_passage.yaml --json /nonexistent_posh_dir/r.json"),
        std::string(
            "bench --scenes scenes/narrow_passage.yaml --json /nonexistent_posh_dir/b.json")}) {
    SCOPED_TRACE(args);
    const Result r = runPosh(args);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_THAT(r.output, HasSubstr("no folder /nonexistent_posh_dir for /nonexistent_posh_dir/"));
    EXPECT_THAT(r.output, Not(HasSubstr("planner:")));
  }
}

// OMPL's own planners' parameters: OMPL converts with a lexical cast that takes nan and throws a
// message without the parameter's name; a negative range was taken silently.
TEST(CliOptions, OmplPlannerParametersAreNamedWhenRejected) {
  const std::pair<std::string, std::string> cases[] = {
      {"range=nan", "range: 'nan' is not a finite number"},
      {"range=inf", "range: 'inf' is not a finite number"},
      {"range=abc", "range: 'abc' is not a finite number"},
      {"range=-1", "range: '-1' is below the lower end of its range"},
  };
  for (const auto& [assignment, message] : cases) {
    SCOPED_TRACE(assignment);
    const Result r =
        runPosh("plan scenes/narrow_passage.yaml --planner RRTConnect --set " + assignment);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_THAT(r.output, HasSubstr("planner RRTConnect: " + message));
  }
  const Result ok =
      runPosh("plan scenes/narrow_passage.yaml --planner RRTConnect --set range=2 --time-limit 1");
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
}

// A scene whose robot starts inside an obstacle loads (every field is in range), but
// `scene validate` says that no episode can start from it, and `posh run` stops with one error.
TEST(CliScenes, AStartInCollisionIsReportedOnce) {
  const TempScene s(scene("{dimension: 2, lower: [0, 0], upper: [20, 20]}", "[10, 10]", "[18, 18]",
                          "{duration: 15, dt: 0.5}",
                          "  - {name: rock, shape: circle, radius: 1, center: [10.5, 10]}\n"));
  const Result v = runPosh("scene validate " + s.path());
  EXPECT_EQ(v.exit_code, 0) << v.output;
  EXPECT_THAT(v.output, HasSubstr("the start is in collision at t = 0 (clearance -1 m"));
  const Result r = runPosh("run " + s.path());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("the start is in collision at t = 0"));
  EXPECT_THAT(r.output, Not(HasSubstr("the start state is invalid")));
}

TEST(CliScenes, HugeWorkspaceIsRejectedInsteadOfANanPath) {
  const TempScene s(scene("{dimension: 2, lower: [-1e300, -1e300], upper: [1e300, 1e300]}",
                          "[-5e299, -5e299]", "[5e299, 5e299]", "{duration: 10, dt: 0.5}"));
  for (const std::string& command : {std::string("plan "), std::string("run ")}) {
    const Result r = runPosh(command + s.path() + " --planner POSH");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_THAT(r.output, HasSubstr(s.path() + ":2: workspace.lower: component 0 is outside "
                                               "the scene range [-1e6, 1e6] m, got -1e300"));
    EXPECT_THAT(r.output, Not(HasSubstr("nan")));
  }
}

TEST(CliScenes, ObstaclesBeyondTheDoubleRangeDoNotHangPlan) {
  std::string obstacles;
  for (int i = 0; i < 8; ++i) {
    obstacles += "  - {shape: circle, radius: 1, center: [" + std::string(i % 2 ? "-" : "") +
                 "1.6e308, " + std::to_string(i) + "]}\n";
  }
  const TempScene s(scene("{dimension: 2, lower: [-1.7e308, -10], upper: [1.7e308, 10]}", "[0, 0]",
                          "[1, 1]", "{duration: 10, dt: 0.5}", obstacles));
  const Result r = runPosh("plan " + s.path() + " --time-limit 1");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("workspace.lower: component 0 is outside the scene range"));
  EXPECT_LT(r.seconds, posh::test::wallClockBound(30.0));
}

TEST(CliScenes, PlanAcrossTheWholeRangeReportsInBoundedTime) {
  // A 2.5e6 m path used to be checked every 1 cm after planning (2.5e8 distance queries, minutes).
  const TempScene s(scene("{dimension: 2, lower: [-1e6, -1e6], upper: [1e6, 1e6]}", "[-9e5, -9e5]",
                          "[9e5, 9e5]", "{duration: 1000, dt: 100}",
                          "  - {shape: circle, radius: 1e5, center: [0, 0]}\n"));
  const Result r = runPosh("plan " + s.path() + " --planner RRTConnect --time-limit 0.5");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("collision_free: yes"));
  EXPECT_LT(r.seconds, posh::test::wallClockBound(30.0)) << r.output;
}

TEST(CliScenes, TooManyLayersIsOneErrorAtLoadTime) {
  // 1e6 layers used to load; plan then failed in the graph and run printed an error per step.
  const TempScene s(scene("{dimension: 2, lower: [0, 0], upper: [20, 20]}", "[1, 1]", "[19, 19]",
                          "{duration: 1000, dt: 0.001}"));
  for (const std::string& command : {std::string("plan "), std::string("run ")}) {
    const Result r = runPosh(command + s.path());
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_THAT(r.output,
                HasSubstr(s.path() + ":6: horizon.dt: duration / dt = 1e6 layers exceeds the "
                                     "limit 10000"));
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  }
  const Result v = runPosh("scene validate " + s.path());
  EXPECT_EQ(v.exit_code, 2);
  EXPECT_THAT(v.output, HasSubstr("exceeds the limit 10000"));
}

}  // namespace
