// Runs every demo program as a user would (default scene, then explicit arguments) and checks
// the exit code and the essential lines of its output.

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

namespace {

struct RunResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

RunResult run(const std::string& command) {
  RunResult r;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buffer{};
  std::size_t n = 0;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
    r.output.append(buffer.data(), n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string demo(const std::string& name) {
  return std::string(POSH_DEMO_DIR) + "/demo_" + name;
}
std::string scene(const std::string& name) {
  return std::string(POSH_SOURCE_DIR) + "/scenes/" + name + ".yaml";
}
// A scratch file name unique to this test, in the working directory of the test run.
std::string scratch(const std::string& file) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return std::string("demo_test_") + info->name() + "_" + file;
}

// Number of output lines that match `re` as a whole.
int countLines(const std::string& text, const std::regex& re) {
  std::istringstream in(text);
  int n = 0;
  for (std::string line; std::getline(in, line);) n += std::regex_match(line, re) ? 1 : 0;
  return n;
}

}  // namespace

TEST(Demos, SimpleSetupSolvesTheDefaultScene) {
  const RunResult r = run(demo("simple_setup"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("multi_obstacle"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("status:  Exact solution"), std::string::npos) << r.output;
  // The parameters set from strings are in effect.
  EXPECT_NE(r.output.find("chains=6"), std::string::npos) << r.output;
  // The path is printed as rows "x y"; it ends at the goal (17, 14).
  EXPECT_GE(countLines(r.output, std::regex(R"(-?[0-9.e+-]+ -?[0-9.e+-]+ *)")), 10) << r.output;
  EXPECT_NE(r.output.find("\n17 14"), std::string::npos) << r.output;
}

TEST(Demos, SimpleSetupTakesASceneArgumentAndReportsBadFiles) {
  const RunResult ok = run(demo("simple_setup") + " " + scene("forest_01"));
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_NE(ok.output.find("forest_01"), std::string::npos) << ok.output;

  const RunResult missing = run(demo("simple_setup") + " /nonexistent/scene.yaml");
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  EXPECT_NE(missing.output.find("/nonexistent/scene.yaml"), std::string::npos) << missing.output;
}

TEST(Demos, OmplBenchmarkWritesALogThatOmplReads) {
  const std::string log = scratch("bench.log");
  std::remove(log.c_str());
  const RunResult r =
      run(demo("ompl_benchmark") + " " + scene("multi_obstacle") + " " + log + " 2 0.3");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("geometric_POSH: solved 2/2"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("geometric_RRTXstatic: solved"), std::string::npos) << r.output;

  std::ifstream in(log);
  ASSERT_TRUE(in) << "no log file " << log;
  std::stringstream text;
  text << in.rdbuf();
  const std::string s = text.str();
  EXPECT_NE(s.find("Experiment posh_multi_obstacle"), std::string::npos);
  EXPECT_NE(s.find("2 planners"), std::string::npos) << s.substr(0, 2000);
  EXPECT_NE(s.find("geometric_POSH"), std::string::npos);
  EXPECT_NE(s.find("geometric_RRTXstatic"), std::string::npos);

  // OMPL's own reader turns the log into a database (skipped where it is not installed).
  if (run("command -v ompl_benchmark_statistics").exit_code != 0) {
    GTEST_SKIP() << "ompl_benchmark_statistics not installed";
  }
  const std::string db = scratch("bench.db");
  std::remove(db.c_str());
  const RunResult stats = run("ompl_benchmark_statistics " + log + " -d " + db);
  EXPECT_EQ(stats.exit_code, 0) << stats.output;
  EXPECT_TRUE(std::ifstream(db).good()) << stats.output;
  std::remove(db.c_str());
  std::remove(log.c_str());
}

TEST(Demos, OnlineReplanningReachesTheGoalOneStepAtATime) {
  const RunResult r = run(demo("online_replanning"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("narrow_passage"), std::string::npos) << r.output;
  // One line per control step, as many as the scene's horizon has layers ("N layers" in the
  // scene summary on the first line), starting at t = 0 from the scene's start (12, 1.5).
  std::smatch layers;
  ASSERT_TRUE(std::regex_search(r.output, layers, std::regex(R"(([0-9]+) layers)"))) << r.output;
  // "  t  (x, y)  status  clearance  ms"
  const std::regex step(
      R"( *[0-9]+\.[0-9]{2}  \( *[0-9.-]+, *[0-9.-]+\)  [A-Za-z ]+ +-?[0-9]+\.[0-9]{3} +[0-9.]+)");
  EXPECT_EQ(countLines(r.output, step), std::stoi(layers[1])) << r.output;
  // The first plan (against predicted motion, so reported approximate by the frozen check) starts
  // at the scene's start.
  EXPECT_NE(r.output.find("  0.00  ( 12.00,   1.50)  "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("horizon reached"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("no collision; success"), std::string::npos) << r.output;
}

// An OMPL application with its own moving obstacle (a TimedValidityChecker, no POSH scene): the
// door closes the short gap after the first plan went through it, POSH switches to the other
// gap and reaches the goal without touching the door's true motion.
TEST(Demos, AppMovingWorldSwitchesGapWhenTheDoorCloses) {
  const RunResult r = run(demo("app_moving_world"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(countLines(r.output, std::regex(R"(\s*0\.00 .* upper .*)")), 1) << r.output;
  EXPECT_GE(countLines(r.output, std::regex(R"(.* lower .*)")), 1) << r.output;
  EXPECT_EQ(countLines(r.output, std::regex(R"(gap switches: [1-9][0-9]*; .* success)")), 1)
      << r.output;
}
