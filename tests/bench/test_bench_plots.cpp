// The benchmark's SVG bar charts (posh bench --plots DIR).
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include <regex>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "posh/bench/Benchmark.h"
#include "posh/bench/Report.h"
#include "posh/viz/BenchPlots.h"

namespace {

namespace fs = std::filesystem;
using namespace posh;

std::string readText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

fs::path tempDir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("posh_plots_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

// Three planners on narrow_passage, two forest scenes and a corridor, two runs each; planner p
// succeeds in run r < p, collides otherwise with intensity 10 (p + 1).
bench::BenchResult handMadeResult() {
  bench::BenchResult r;
  r.runs = 2;
  r.scenes = {"narrow_passage", "forest_01", "forest_02", "corridor"};
  r.scene_data.assign(r.scenes.size(), nullptr);
  for (const char* label : {"POSH", "GPMP2", "RRTstar"}) {
    bench::PlannerSpec spec;
    spec.label = spec.planner = label;
    r.planners.push_back(spec);
  }
  r.threads = 2;
  r.budget = 0.5;
  r.started = "2024-01-01 12:00:00";
  r.episodes.resize(r.scenes.size() * r.planners.size() * static_cast<std::size_t>(r.runs));
  for (std::size_t s = 0; s < r.scenes.size(); ++s) {
    for (std::size_t p = 0; p < r.planners.size(); ++p) {
      for (std::size_t run = 0; run < 2; ++run) {
        auto& e = r.episodes[(s * r.planners.size() + p) * 2 + run];
        e.scene = r.scenes[s];
        e.planner = r.planners[p].label;
        e.run = run;
        auto& m = e.metrics;
        m.success = run < p;
        m.collided = !m.success;
        m.collision_intensity = m.collided ? 10.0 * static_cast<double>(p + 1) : 0.0;
        m.time_first_ms = 100.0 * static_cast<double>(p + 1);
        m.step_times_ms = {5.0 * static_cast<double>(p + 1), 20.0 * static_cast<double>(p + 1)};
        m.steps = 3;
      }
    }
  }
  return r;
}

TEST(BenchPlots, WritesOneChartPerSceneSetAndMetricAndAnIndex) {
  const auto result = handMadeResult();
  const fs::path dir = tempDir("sets") / "nested";  // created, with its parent
  const auto files = viz::writeBenchPlots(result, dir.string());

  const std::vector<std::string> sets = {"narrow_passage", "forest", "corridor"};
  const std::vector<std::string> metrics = {"success", "collision_intensity", "time_step",
                                            "time_first"};
  ASSERT_EQ(files.size(), sets.size() * metrics.size() + 1);
  EXPECT_EQ(fs::path(files.back()).filename(), "index.html");
  const std::string index = readText(dir / "index.html");
  for (const auto& set : sets) {
    for (const auto& metric : metrics) {
      const std::string name = set + "_" + metric + ".svg";
      SCOPED_TRACE(name);
      ASSERT_TRUE(fs::is_regular_file(dir / name));
      const std::string svg = readText(dir / name);
      EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
      EXPECT_NE(svg.find("<svg xmlns=\"http://www.w3.org/2000/svg\""), std::string::npos);
      EXPECT_EQ(svg.substr(svg.size() - 7), "</svg>\n");
      EXPECT_EQ(count(svg, "<g"), count(svg, "</g>"));
      EXPECT_EQ(count(svg, "<text"), count(svg, "</text>"));
      // One bar per planner, each named (under the bar and in the legend).
      EXPECT_EQ(count(svg, "class=\"bar\""), 3u);
      for (const char* planner : {"POSH", "GPMP2", "RRTstar"}) {
        EXPECT_NE(svg.find(std::string("data-planner=\"") + planner + "\""), std::string::npos);
        EXPECT_GE(count(svg, std::string(">") + planner + "</text>"), 2u);
      }
      // The title names the set and its runs, as the Markdown headings do.
      const std::string runs = set == "forest"
                                   ? "forest (2 scenes \u00d7 2 runs = 4 episodes per planner)"
                                   : set + " (2 runs per planner)";
      EXPECT_NE(svg.find(runs), std::string::npos);
      EXPECT_NE(svg.find("class=\"legend\""), std::string::npos);
      // Relative links only.
      EXPECT_NE(index.find("<img src=\"" + name + "\""), std::string::npos);
    }
  }
  EXPECT_EQ(count(index, "<img "), sets.size() * metrics.size());
  EXPECT_EQ(index.find(dir.string()), std::string::npos);
  fs::remove_all(dir.parent_path());
}

TEST(BenchPlots, ChartsShowTheTableValues) {
  const auto result = handMadeResult();
  const auto sets = bench::sceneSets(result);
  ASSERT_EQ(sets.size(), 3u);
  EXPECT_EQ(sets[1].name, "forest");
  EXPECT_EQ(sets[1].scenes, (std::vector<std::size_t>{1, 2}));
  const auto columns = bench::sceneSetAggregates(result, sets[1]);
  ASSERT_EQ(columns.size(), 3u);

  const std::string success = viz::benchChartSvg(columns, viz::BenchMetric::SuccessRate, "forest");
  EXPECT_NE(success.find(">0.0</text>"), std::string::npos);    // POSH
  EXPECT_NE(success.find(">50.0</text>"), std::string::npos);   // GPMP2
  EXPECT_NE(success.find(">100.0</text>"), std::string::npos);  // RRTstar, and the axis top
  EXPECT_NE(success.find(">2/4 runs</text>"), std::string::npos);
  EXPECT_NE(success.find("Success rate (%)"), std::string::npos);

  const std::string collision =
      viz::benchChartSvg(columns, viz::BenchMetric::CollisionIntensity, "forest");
  EXPECT_NE(collision.find(">10.00</text>"), std::string::npos);
  EXPECT_NE(collision.find(">20.00</text>"), std::string::npos);
  EXPECT_NE(collision.find(">0.00</text>"), std::string::npos);  // RRTstar never collided
  EXPECT_NE(collision.find(">0/4 collided</text>"), std::string::npos);

  // Pooled step times of GPMP2 {10, 40} x 4: nearest-rank median 10, p95 40.
  const std::string step = viz::benchChartSvg(columns, viz::BenchMetric::TimeStep, "forest");
  EXPECT_EQ(count(step, "class=\"whisker\""), 3u);
  EXPECT_NE(step.find(">p95 40.0</text>"), std::string::npos);
  // The median is the bar's bold label: exactly "10.0" (a bare find("10.0") would also match
  // "100.0" or an axis tick).
  EXPECT_TRUE(std::regex_search(
      step,
      std::regex("font-weight=\"bold\" fill=\"[^\"]*\"[^>]*>10\\.0( \\(p95 40\\.0\\))?</text>")))
      << step;

  const std::string first = viz::benchChartSvg(columns, viz::BenchMetric::TimeFirst, "forest");
  for (const char* v : {">100.0</text>", ">200.0</text>", ">300.0</text>"}) {
    EXPECT_NE(first.find(v), std::string::npos) << v;
  }
}

TEST(BenchPlots, EscapesNamesAndSurvivesMissingValues) {
  bench::Aggregate a;
  a.planner = "A<B&\"C\"";
  a.runs = 1;
  a.time_step_ms = std::numeric_limits<double>::quiet_NaN();
  a.time_step_p95_ms = std::numeric_limits<double>::quiet_NaN();
  const std::string svg = viz::benchChartSvg({a}, viz::BenchMetric::TimeStep, "x & y");
  EXPECT_EQ(svg.find("A<B"), std::string::npos);
  EXPECT_NE(svg.find("A&lt;B&amp;&quot;C&quot;"), std::string::npos);
  EXPECT_NE(svg.find("x &amp; y"), std::string::npos);
  EXPECT_EQ(count(svg, "class=\"bar\""), 1u);
  EXPECT_NE(svg.find(">-</text>"), std::string::npos);
  EXPECT_EQ(svg.find("nan"), std::string::npos);

  EXPECT_EQ(viz::plotFileStem("forest"), "forest");
  EXPECT_EQ(viz::plotFileStem("a b/c"), "a_b_c");
  EXPECT_EQ(viz::plotFileStem(".."), "_..");
}

int runBench(const std::string& arguments, std::string* output) {
  const fs::path out =
      fs::temp_directory_path() / ("posh_bench_plots_cli_" + std::to_string(::getpid()));
  const std::string cmd = std::string("cd ") + POSH_SOURCE_DIR + " && " + POSH_CLI + " bench " +
                          arguments + " > " + out.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  *output = readText(out);
  fs::remove(out);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(BenchPlotsCli, ChecksTheFolderBeforeRunning) {
  std::string out;
  // Cannot be created: fails before any episode runs.
  EXPECT_EQ(runBench("--runs 1 --plots /proc/posh_plots_test", &out), 2);
  EXPECT_NE(out.find("/proc/posh_plots_test"), std::string::npos) << out;
  EXPECT_EQ(out.find("per planner)"), std::string::npos) << out;
  // A file, not a folder.
  const fs::path file = tempDir("file");
  std::ofstream(file) << "x";
  EXPECT_EQ(runBench("--runs 1 --plots " + file.string(), &out), 2);
  fs::remove(file);
  EXPECT_NE(out.find("--plots DIR"), std::string::npos) << out;  // the usage text
}

}  // namespace
