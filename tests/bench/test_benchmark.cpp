// The Monte-Carlo benchmark harness and its outputs (docs/design.md §9).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <ompl/util/Console.h>

#include "TestTime.h"
#include "posh/bench/BenchConfig.h"
#include "posh/bench/Benchmark.h"
#include "posh/bench/Report.h"
#include "posh/scene/SceneLoader.h"

namespace {

namespace fs = std::filesystem;
using namespace posh;

// OMPL reports every parameter it sets at debug level.
[[maybe_unused]] const bool kQuietOmpl = (ompl::msg::setLogLevel(ompl::msg::LOG_ERROR), true);

// ---- a minimal JSON reader, enough to check the output's shape -----------------------------

struct Json {
  enum Kind { Null, Bool, Number, String, Array, Object } kind = Null;
  double number = 0.0;
  bool boolean = false;
  std::string string;
  std::vector<Json> array;
  std::vector<std::pair<std::string, Json>> object;  // in file order

  const Json* get(const std::string& key) const {
    for (const auto& [k, v] : object) {
      if (k == key) return &v;
    }
    return nullptr;
  }
  std::vector<std::string> keys() const {
    std::vector<std::string> out;
    for (const auto& kv : object) out.push_back(kv.first);
    return out;
  }
};

class JsonReader {
 public:
  explicit JsonReader(const std::string& text) : s_(text) {}
  Json document() {
    Json v = value();
    space();
    if (i_ != s_.size()) fail("trailing characters");
    return v;
  }

 private:
  [[noreturn]] void fail(const std::string& what) {
    throw std::runtime_error("JSON: " + what + " at offset " + std::to_string(i_));
  }
  void space() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  bool literal(const char* word) {
    const std::string w(word);
    if (s_.compare(i_, w.size(), w) != 0) return false;
    i_ += w.size();
    return true;
  }
  std::string str() {
    if (s_[i_] != '"') fail("expected a string");
    ++i_;
    std::string out;
    while (i_ < s_.size() && s_[i_] != '"') {
      if (s_[i_] == '\\') {
        ++i_;
        if (i_ >= s_.size()) fail("bad escape");
        const char c = s_[i_];
        if (c == 'u') {
          out += '?';
          i_ += 4;
        } else {
          out += c == 'n' ? '\n' : c == 't' ? '\t' : c == 'r' ? '\r' : c;
        }
        ++i_;
      } else {
        out += s_[i_++];
      }
    }
    if (i_ >= s_.size()) fail("unterminated string");
    ++i_;
    return out;
  }
  Json value() {
    space();
    if (i_ >= s_.size()) fail("unexpected end");
    Json v;
    const char c = s_[i_];
    if (c == '{') {
      v.kind = Json::Object;
      ++i_;
      space();
      if (s_[i_] == '}') {
        ++i_;
        return v;
      }
      while (true) {
        space();
        std::string k = str();
        space();
        if (s_[i_++] != ':') fail("expected ':'");
        v.object.emplace_back(k, value());
        space();
        if (s_[i_] == ',') {
          ++i_;
          continue;
        }
        if (s_[i_++] != '}') fail("expected '}'");
        return v;
      }
    }
    if (c == '[') {
      v.kind = Json::Array;
      ++i_;
      space();
      if (s_[i_] == ']') {
        ++i_;
        return v;
      }
      while (true) {
        v.array.push_back(value());
        space();
        if (s_[i_] == ',') {
          ++i_;
          continue;
        }
        if (s_[i_++] != ']') fail("expected ']'");
        return v;
      }
    }
    if (c == '"') {
      v.kind = Json::String;
      v.string = str();
      return v;
    }
    if (literal("null")) return v;
    if (literal("true") || literal("false")) {
      v.kind = Json::Bool;
      v.boolean = s_[i_ - 1] == 'e' && s_[i_ - 2] == 'u';
      return v;
    }
    std::size_t used = 0;
    try {
      v.number = std::stod(s_.substr(i_), &used);
    } catch (const std::exception&) {
      fail("bad value");
    }
    v.kind = Json::Number;
    i_ += used;
    return v;
  }
  const std::string& s_;
  std::size_t i_ = 0;
};

// ---- the shared benchmark runs ------------------------------------------------------------

std::shared_ptr<const scene::Scene> narrowPassage() {
  static const auto sc = std::make_shared<const scene::Scene>(
      scene::loadScene(std::string(POSH_SOURCE_DIR) + "/scenes/narrow_passage.yaml"));
  return sc;
}

bench::BenchOptions smallOptions(unsigned threads) {
  bench::BenchOptions o;
  o.scenes = {narrowPassage()};
  o.planners = {"POSH", "GPMP2"};
  o.runs = 2;
  o.threads = threads;
  // Scaled (TestTime.h) so that a sanitizer build, too, has episodes that finish within it.
  o.budget = posh::test::planningBudget(0.1);
  return o;
}

const bench::BenchResult& singleThreaded() {
  static const bench::BenchResult r = [] {
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    return bench::runBenchmark(smallOptions(1));
  }();
  return r;
}

const bench::BenchResult& twoThreads() {
  static const bench::BenchResult r = [] {
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    std::ostringstream progress;
    auto o = smallOptions(2);
    o.progress = &progress;
    auto result = bench::runBenchmark(o);
    // One progress line per episode.
    const std::string text = progress.str();
    EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 4) << text;
    EXPECT_NE(text.find("[4/4] narrow_passage "), std::string::npos) << text;
    EXPECT_NE(text.find(" s elapsed"), std::string::npos) << text;
    return result;
  }();
  return r;
}

const std::vector<std::string> kEntryKeys = {"planner",
                                             "scene",
                                             "runs",
                                             "success_rate",
                                             "collision_intensity",
                                             "distance",
                                             "homotopy_switches",
                                             "time_first_ms",
                                             "time_step_ms",
                                             "time_step_p95_ms",
                                             "feasible_rate",
                                             "limit_time_to_goal",
                                             "extra"};

TEST(Benchmark, SmokeRunFillsEveryEpisode) {
  const auto& r = singleThreaded();
  ASSERT_EQ(r.episodes.size(), 4u);
  EXPECT_EQ(r.threads, 1u);
  for (std::size_t p = 0; p < 2; ++p) {
    for (std::size_t run = 0; run < 2; ++run) {
      const auto& e = r.at(0, p, run);
      EXPECT_EQ(e.scene, "narrow_passage");
      EXPECT_EQ(e.planner, p == 0 ? "POSH" : "GPMP2");
      EXPECT_EQ(e.run, run);
      EXPECT_EQ(e.metrics.steps, narrowPassage()->horizon.layers());
      EXPECT_EQ(static_cast<int>(e.metrics.step_times_ms.size()), e.metrics.steps - 1);
      EXPECT_GT(e.metrics.distance, 0.0);
    }
  }
  // Config-free run: the graph planners get no parameters, but report their settings.
  EXPECT_TRUE(r.planners[0].parameters.empty());
  EXPECT_EQ(r.planners[0].settings.count("chains"), 1u);
  EXPECT_TRUE(r.planners[0].graph_planner);
}

TEST(Benchmark, JsonHasExactlyThePaperShape) {
  const auto& r = singleThreaded();
  const std::string text = bench::toJson(r);
  const Json doc = JsonReader(text).document();
  ASSERT_EQ(doc.kind, Json::Object);
  EXPECT_EQ(doc.keys(), (std::vector<std::string>{"runs_per_scene", "results", "totals",
                                                  "skipped_scenes", "skipped"}));
  EXPECT_EQ(doc.get("skipped_scenes")->number, 0.0);
  ASSERT_EQ(doc.get("runs_per_scene")->kind, Json::Number);
  EXPECT_EQ(doc.get("runs_per_scene")->number, 2.0);
  const Json* results = doc.get("results");
  const Json* all = doc.get("totals");
  ASSERT_EQ(results->kind, Json::Array);
  ASSERT_EQ(all->kind, Json::Array);
  ASSERT_EQ(results->array.size(), 2u);
  ASSERT_EQ(all->array.size(), 2u);
  for (const Json* list : {results, all}) {
    for (const auto& e : list->array) {
      ASSERT_EQ(e.kind, Json::Object);
      EXPECT_EQ(e.keys(), kEntryKeys);
      EXPECT_EQ(e.get("planner")->kind, Json::String);
      EXPECT_EQ(e.get("runs")->number, 2.0);
      const double rate = e.get("success_rate")->number;
      EXPECT_GE(rate, 0.0);
      EXPECT_LE(rate, 1.0);
      for (const char* k : {"collision_intensity", "distance", "homotopy_switches", "time_first_ms",
                            "time_step_ms", "time_step_p95_ms"}) {
        EXPECT_EQ(e.get(k)->kind, Json::Number) << k;
      }
      EXPECT_EQ(e.get("extra")->kind, Json::Object);
      EXPECT_NE(e.get("extra")->get("min_clearance"), nullptr);
      // The narrow passage is feasible in both worlds (the guard leaves an entrance open).
      EXPECT_EQ(e.get("feasible_rate")->number, 1.0);
      EXPECT_EQ(e.get("limit_time_to_goal")->kind, Json::Number);
      EXPECT_NE(e.get("extra")->get("success_among_feasible"), nullptr);
    }
  }
  EXPECT_EQ(results->array[0].get("scene")->string, "narrow_passage");
  EXPECT_EQ(all->array[0].get("scene")->string, "all");
  EXPECT_EQ(all->array[1].get("planner")->string, "GPMP2");
}

TEST(Benchmark, GraphPlannersAreDeterministicAcrossThreadCounts) {
  const auto& a = singleThreaded();
  const auto& b = twoThreads();
  EXPECT_EQ(b.threads, 2u);
  ASSERT_EQ(a.episodes.size(), b.episodes.size());
  // A planner call that ran into the budget was cut by wall time, which no seed controls: such
  // episodes (only on a heavily loaded machine) are not compared.
  auto hitBudget = [&](const online::EpisodeMetrics& m) {
    const double limit_ms = 0.9 * 1000.0 * a.budget;
    if (m.time_first_ms >= limit_ms) return true;
    return std::any_of(m.step_times_ms.begin(), m.step_times_ms.end(),
                       [&](double t) { return t >= limit_ms; });
  };
  std::size_t compared = 0;
  for (std::size_t i = 0; i < a.episodes.size(); ++i) {
    const auto& x = a.episodes[i].metrics;
    const auto& y = b.episodes[i].metrics;
    SCOPED_TRACE(a.episodes[i].planner + " run " + std::to_string(a.episodes[i].run));
    if (hitBudget(x) || hitBudget(y)) continue;
    ++compared;
    EXPECT_EQ(a.episodes[i].planner, b.episodes[i].planner);
    EXPECT_EQ(x.success, y.success);
    EXPECT_EQ(x.collided, y.collided);
    EXPECT_DOUBLE_EQ(x.distance, y.distance);
    EXPECT_DOUBLE_EQ(x.collision_intensity, y.collision_intensity);
    EXPECT_EQ(x.homotopy_switches, y.homotopy_switches);
  }
  if (compared == 0) GTEST_SKIP() << "every episode ran into the planning budget (machine busy)";
}

TEST(Benchmark, FirstRunSelectsTheSameWorldsAsAnOffsetInALongerRun) {
  // Runs {1} alone are run 1 of the default range {0, 1}: same seed, same world, same episode.
  const auto& a = singleThreaded();
  auto o = smallOptions(1);
  o.planners = {"GPMP2"};
  o.runs = 1;
  o.first_run = 1;
  const auto b = bench::runBenchmark(o);
  EXPECT_EQ(b.first_run, 1u);
  ASSERT_EQ(b.episodes.size(), 1u);
  EXPECT_EQ(b.at(0, 0, 0).run, 1u);
  const auto& x = a.at(0, 1, 1).metrics;  // GPMP2, run 1
  const auto& y = b.at(0, 0, 0).metrics;
  EXPECT_EQ(x.success, y.success);
  EXPECT_DOUBLE_EQ(x.distance, y.distance);
  EXPECT_DOUBLE_EQ(x.collision_intensity, y.collision_intensity);
  EXPECT_EQ(x.homotopy_switches, y.homotopy_switches);
  // ... and run 0 is a different world.
  EXPECT_NE(a.at(0, 1, 0).metrics.distance, y.distance);
  EXPECT_NE(bench::toMarkdown(b).find("run indices 1 to 1"), std::string::npos);
}

TEST(Benchmark, LimitOncePerSceneAndRun) {
  const auto& r = singleThreaded();
  ASSERT_EQ(r.limits.size(), 2u);  // one scene x two runs, not per planner
  for (std::size_t run = 0; run < 2; ++run) {
    const bench::LimitOutcome* limit = r.limitAt(0, run);
    ASSERT_NE(limit, nullptr);
    EXPECT_TRUE(limit->computed);
    EXPECT_TRUE(limit->feasible);
    // No robot arrives before its straight run at full speed: 21 m minus the goal tolerance
    // at 3 m/s; and at a step boundary.
    EXPECT_GE(limit->time_to_goal, (21.0 - 0.5) / 3.0);
    EXPECT_DOUBLE_EQ(std::fmod(limit->time_to_goal, 0.5), 0.0);
    // Computed for this run's world: the same as on its own.
    const auto alone = bench::computeLimit(narrowPassage(), run, 10);
    EXPECT_EQ(alone.feasible, limit->feasible);
    EXPECT_EQ(alone.time_to_goal, limit->time_to_goal);
  }
  // Every success of a planner is on a feasible episode: the limit is never beaten.
  for (const auto& e : r.episodes) {
    if (!e.metrics.success) continue;
    const auto* limit = r.limitAt(0, e.run);
    EXPECT_TRUE(limit->feasible);
  }
}

TEST(Benchmark, StartInCollisionIsSkippedUnlessStrict) {
  auto blocked = std::make_shared<scene::Scene>(*narrowPassage());
  blocked->name = "blocked";
  blocked->start = Eigen::Vector3d(12.0, 13.0, 0.0);  // inside the front wall
  auto o = smallOptions(1);
  o.scenes = {blocked, narrowPassage()};
  o.planners = {"GPMP2"};
  o.runs = 1;
  const auto r = bench::runBenchmark(o);
  ASSERT_EQ(r.skipped.size(), 1u);
  EXPECT_EQ(r.skipped[0].scene, "blocked");
  EXPECT_NE(r.skipped[0].reason.find("in collision at t = 0"), std::string::npos);
  EXPECT_EQ(r.scenes, std::vector<std::string>{"narrow_passage"});
  EXPECT_EQ(r.episodes.size(), 1u);
  const std::string md = bench::toMarkdown(r);
  EXPECT_NE(md.find("Skipped 1 scene (start in collision at t = 0)"), std::string::npos) << md;
  EXPECT_NE(md.find("- blocked: "), std::string::npos) << md;
  const Json doc = JsonReader(bench::toJson(r)).document();
  EXPECT_EQ(doc.get("skipped_scenes")->number, 1.0);
  ASSERT_EQ(doc.get("skipped")->array.size(), 1u);
  EXPECT_EQ(doc.get("skipped")->array[0].get("scene")->string, "blocked");
  o.strict = true;
  try {
    bench::runBenchmark(o);
    ADD_FAILURE() << "strict ran a scene whose start is in collision";
  } catch (const bench::BenchError& e) {
    EXPECT_NE(std::string(e.what()).find("scene blocked"), std::string::npos) << e.what();
  }
  o.strict = false;
  o.scenes = {blocked};
  EXPECT_THROW(bench::runBenchmark(o), bench::BenchError);  // nothing left to run
}

TEST(Aggregate, LimitRowsCountOnlyFeasibleEpisodes) {
  bench::BenchResult r;
  r.runs = 4;
  r.scenes = {"crossing_1"};
  r.scene_data = {nullptr};
  r.planners.resize(1);
  r.planners[0].label = "POSH";
  r.episodes.resize(4);
  r.limits.resize(4);
  // Runs 0-2 feasible (earliest 10, 10, 20 s), run 3 not. POSH succeeds in runs 0 and 3 (3 is
  // impossible for the limit's conservative grid but not for the robot: it still counts as a
  // success, not as one among feasible) and fails run 1.
  for (std::size_t i = 0; i < 4; ++i) {
    r.limits[i].computed = true;
    r.limits[i].feasible = i < 3;
    r.limits[i].time_to_goal = i < 2 ? 10.0 : (i == 2 ? 20.0 : NAN);
    r.limits[i].wall_ms = 2.0;
    r.episodes[i].wall_seconds = 0.1;
    auto& m = r.episodes[i].metrics;
    m.success = i == 0 || i == 3 || i == 2;
    m.time_to_goal = m.success ? 15.0 : -1.0;
  }
  const auto a = bench::aggregate(r, 0, {0}, "crossing");
  EXPECT_EQ(a.feasible_runs, 3);
  EXPECT_DOUBLE_EQ(a.feasible_rate, 0.75);
  EXPECT_DOUBLE_EQ(a.limit_time_to_goal, 40.0 / 3.0);
  EXPECT_DOUBLE_EQ(a.success_among_feasible, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(a.time_to_goal_ratio, (15.0 / 10.0 + 15.0 / 20.0) / 2.0);
  EXPECT_DOUBLE_EQ(a.limit_ms, 2.0);
  EXPECT_DOUBLE_EQ(a.episode_ms, 100.0);
  const std::string md = bench::toMarkdown(r);
  EXPECT_NE(md.find("| *Feasible (limit) (%)* | 75.0 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| *Success among feasible (%)* | 66.7 |"), std::string::npos) << md;
  // Without limits the rows are blank, not zero.
  r.limits.clear();
  EXPECT_TRUE(std::isnan(bench::aggregate(r, 0, {0}, "crossing").feasible_rate));
}

TEST(Benchmark, MarkdownHasThePaperRows) {
  const std::string md = bench::toMarkdown(singleThreaded());
  EXPECT_NE(md.find("## narrow_passage"), std::string::npos) << md;
  EXPECT_NE(md.find("| Metric | POSH | GPMP2 |"), std::string::npos) << md;
  for (const char* row : {"| Success Rate (%) |", "| Collision Intensity (%) |", "| Distance (m) |",
                          "| Homotopy Switches |", "| Avg. Comp. Time (ms) at t=0 |",
                          "| Comp. Time (ms) at t>0, median (p95) |", "## Per scene",
                          "| narrow_passage | POSH |", "| narrow_passage | GPMP2 |"}) {
    EXPECT_NE(md.find(row), std::string::npos) << row << "\n" << md;
  }
  EXPECT_NE(md.find("**"), std::string::npos) << "a best value is bold\n" << md;
}

TEST(Benchmark, OmplLogParsesWithOmplBenchmarkStatistics) {
  const auto& r = singleThreaded();
  const std::string log = bench::toOmplLog(r, 0);
  EXPECT_EQ(log.rfind("OMPL version ", 0), 0u);
  EXPECT_NE(log.find("\nExperiment narrow_passage\n"), std::string::npos);
  EXPECT_NE(log.find("\ngeometric_POSH\n"), std::string::npos);
  EXPECT_NE(log.find("\n2 runs\n"), std::string::npos);
  const char* script = "/usr/bin/ompl_benchmark_statistics";
  if (!fs::exists(script) || std::system("python3 -c 'import sqlite3' >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "ompl_benchmark_statistics (Debian package ompl-demos) is not installed";
  }
  const fs::path dir =
      fs::temp_directory_path() / ("posh_bench_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path log_file = dir / "narrow_passage.log", db = dir / "bench.db";
  std::ofstream(log_file) << log;
  const std::string cmd = std::string(script) + " -d " + db.string() + " " + log_file.string() +
                          " > " + (dir / "out.txt").string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  ASSERT_TRUE(fs::exists(db));
  const std::string query =
      "python3 -c \"import sqlite3,sys; c=sqlite3.connect(sys.argv[1]); "
      "print(c.execute('select count(*) from runs').fetchone()[0], "
      "c.execute('select count(*) from experiments').fetchone()[0], "
      "c.execute('select count(*) from plannerConfigs').fetchone()[0], "
      "c.execute('select count(*) from runs where distance > 0 and time > 0').fetchone()[0])\" " +
      db.string() + " > " + (dir / "q.txt").string();
  ASSERT_EQ(std::system(query.c_str()), 0);
  std::ifstream q(dir / "q.txt");
  int runs = 0, experiments = 0, configs = 0, with_distance = 0;
  q >> runs >> experiments >> configs >> with_distance;
  EXPECT_EQ(runs, 4);
  EXPECT_EQ(experiments, 1);
  EXPECT_EQ(configs, 2);
  EXPECT_EQ(with_distance, 4);
  fs::remove_all(dir);
}

// ---- aggregation on synthetic episodes ------------------------------------------------------

TEST(Aggregate, FollowsThePaperDefinitions) {
  bench::BenchResult r;
  r.runs = 4;
  r.scenes = {"forest_01", "forest_02"};
  r.scene_data = {nullptr, nullptr};
  r.planners.resize(1);
  r.planners[0].label = "POSH";
  r.episodes.resize(8);
  for (std::size_t i = 0; i < 8; ++i) {
    auto& m = r.episodes[i].metrics;
    m.distance = static_cast<double>(i);
    m.homotopy_switches = static_cast<int>(i % 2);
    m.time_first_ms = 10.0;
    m.step_times_ms = {static_cast<double>(i), 100.0 + static_cast<double>(i)};
    m.success = i < 2;
    m.time_to_goal = m.success ? 10.0 + static_cast<double>(i) : -1.0;
    m.collided = i >= 6;
    m.collision_intensity = m.collided ? 10.0 * static_cast<double>(i - 5) : 0.0;  // 10, 20
    m.min_clearance = 1.0;
    m.infeasible_steps = 2;
  }
  const auto first = bench::aggregate(r, 0, {0}, "forest_01");
  EXPECT_EQ(first.runs, 4);
  EXPECT_DOUBLE_EQ(first.success_rate, 0.5);
  EXPECT_DOUBLE_EQ(first.collision_intensity, 0.0);  // nothing collided
  EXPECT_DOUBLE_EQ(first.distance, 1.5);
  EXPECT_DOUBLE_EQ(first.time_to_goal, 10.5);

  const auto all = bench::totals(r).at(0);
  EXPECT_EQ(all.scene, "all");
  EXPECT_EQ(all.runs, 8);
  EXPECT_DOUBLE_EQ(all.success_rate, 0.25);
  EXPECT_DOUBLE_EQ(all.collision_intensity, 15.0);  // over the two runs that collided
  EXPECT_DOUBLE_EQ(all.collision_intensity_all, 30.0 / 8.0);
  EXPECT_EQ(all.collided_runs, 2);
  EXPECT_DOUBLE_EQ(all.homotopy_switches, 0.5);
  EXPECT_DOUBLE_EQ(all.time_first_ms, 10.0);
  // Pooled step times 0..7 and 100..107: nearest-rank median 7, p95 107.
  EXPECT_DOUBLE_EQ(all.time_step_ms, 7.0);
  EXPECT_DOUBLE_EQ(all.time_step_p95_ms, 107.0);
  EXPECT_DOUBLE_EQ(all.infeasible_steps, 2.0);

  // Both forest scenes make one "forest" table.
  const std::string md = bench::toMarkdown(r);
  EXPECT_NE(md.find("## forest (2 scenes \u00d7 4 runs = 8 episodes per planner)"),
            std::string::npos)
      << md;
  EXPECT_EQ(bench::sceneSet("forest_13"), "forest");
  EXPECT_EQ(bench::sceneSet("narrow_passage"), "narrow_passage");
}

TEST(Report, OmplLogPaths) {
  EXPECT_EQ(bench::omplLogPath("out/b.log", "forest_01", 1), "out/b.log");
  EXPECT_EQ(bench::omplLogPath("out/b.log", "forest_01", 3), "out/b.forest_01.log");
  EXPECT_EQ(bench::omplLogPath("out.d/b", "forest_01", 3), "out.d/b.forest_01");
  EXPECT_EQ(bench::omplLogPath("logs/{scene}.log", "forest_01", 3), "logs/forest_01.log");
}

// ---- settings file and parameter resolution -------------------------------------------------

TEST(BenchConfig, ReadsSharedPlannerAndVariantEntries) {
  const auto c = bench::parseBenchConfig(
      "shared: {safety_distance: 0.4}\n"
      "POSH:\n"
      "  chains: 4\n"
      "  interconnect_ratio: 0.25\n"
      "POSH_N2: {planner: POSH, chains: 2}\n"
      "RRTConnect: {range: 2.0}\n",
      "bench.yaml");
  EXPECT_EQ(c.shared.at("safety_distance").value, "0.4");
  EXPECT_EQ(c.sections.at("POSH").parameters.at("interconnect_ratio").line, 4);
  EXPECT_TRUE(c.sections.at("POSH_N2").variant);

  bench::BenchOptions o;
  o.config = c;
  o.planners = {"POSH_N2", "GPMP2", "RRTConnect"};
  o.parameters = {{"qc", "2"}, {"POSH_N2.interconnect_noise", "50"}};
  const auto specs = bench::resolvePlanners(o);
  ASSERT_EQ(specs.size(), 3u);
  EXPECT_EQ(specs[0].planner, "POSH");
  EXPECT_EQ(specs[0].parameters.at("chains"), "2");  // the variant overrides POSH's 4
  EXPECT_EQ(specs[0].parameters.at("interconnect_ratio"), "0.25");  // inherited from POSH
  EXPECT_EQ(specs[0].parameters.at("safety_distance"), "0.4");
  EXPECT_EQ(specs[0].parameters.at("interconnect_noise"), "50");
  EXPECT_EQ(specs[1].parameters.at("safety_distance"), "0.4");  // shared: graph planners
  EXPECT_EQ(specs[1].parameters.at("qc"), "2");
  EXPECT_EQ(specs[2].parameters.count("safety_distance"), 0u);  // not a graph planner
  EXPECT_EQ(specs[2].parameters.at("range"), "2.0");
  EXPECT_EQ(specs[2].parameters.count("qc"), 0u);  // RRTConnect has no qc
}

void expectError(const std::function<void()>& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no error";
  } catch (const bench::BenchError& e) {
    for (const auto& p : parts)
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos)
          << "'" << p << "' not in: " << e.what();
  }
}

TEST(BenchConfig, ErrorsNameFileAndLine) {
  expectError([] { bench::parseBenchConfig("POSH:\n  chains: 4\n  chainz: 2\n", "b.yaml"); },
              {"b.yaml:3:", "chainz", "interconnect_ratio"});
  expectError([] { bench::parseBenchConfig("\nPOSHH: {chains: 2}\n", "b.yaml"); },
              {"b.yaml:2:", "unknown planner 'POSHH'", "GPMPGraph"});
  expectError([] { bench::parseBenchConfig("V: {planner: Nope}\n", "b.yaml"); },
              {"b.yaml:1:", "Nope"});
  expectError([] { bench::parseBenchConfig("shared: {chains: 2}\n", "b.yaml"); },
              {"b.yaml:1:", "GPMP2", "chains"});  // GPMP2 has no chains
  expectError([] { bench::parseBenchConfig("POSH: {chains: 100}\n", "b.yaml"); },
              {"b.yaml:1:", "chains: '100' is out of range", "[1, 64]"});
  expectError([] { bench::parseBenchConfig("POSH: [1, 2\n", "b.yaml"); }, {"b.yaml:"});
  expectError([] { bench::loadBenchConfig("/nonexistent/bench.yaml"); },
              {"/nonexistent/bench.yaml:0:"});
}

TEST(BenchConfig, CommittedFileLoads) {
  const auto c = bench::loadBenchConfig(std::string(POSH_SOURCE_DIR) + "/config/bench.yaml");
  bench::BenchOptions o;
  o.config = c;
  o.planners = {"POSH", "GPMP2", "GPMPGraph"};
  EXPECT_EQ(bench::resolvePlanners(o).size(), 3u);
}

TEST(ResolvePlanners, RejectsUnknownPlannersAndParameters) {
  bench::BenchOptions o;
  o.planners = {"POSH", "Nope"};
  expectError([&] { bench::resolvePlanners(o); }, {"unknown planner 'Nope'", "RRTConnect"});
  o.planners = {"POSH", "GPMP2"};
  o.parameters = {{"no_such_parameter", "1"}};
  expectError([&] { bench::resolvePlanners(o); }, {"no_such_parameter", "GPMP2:", "qc"});
  o.parameters = {{"RRTstar.range", "1"}};
  expectError([&] { bench::resolvePlanners(o); }, {"not a selected planner"});
  o.parameters = {{"GPMP2.chains", "2"}};
  expectError([&] { bench::resolvePlanners(o); }, {"GPMP2", "chains"});
  o.parameters = {{"chains", "3"}};  // only POSH has it
  const auto specs = bench::resolvePlanners(o);
  EXPECT_EQ(specs[0].parameters.at("chains"), "3");
  EXPECT_EQ(specs[1].parameters.count("chains"), 0u);
}

// ---- the command line: invalid input fails before any episode runs -------------------------

int runCli(const std::string& arguments, std::string* output = nullptr) {
  const fs::path out = fs::temp_directory_path() / ("posh_bench_cli_" + std::to_string(::getpid()));
  const std::string cmd = std::string("cd ") + POSH_SOURCE_DIR + " && " + POSH_CLI + " bench " +
                          arguments + " > " + out.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  if (output) {
    std::ifstream in(out);
    std::ostringstream s;
    s << in.rdbuf();
    *output = s.str();
  }
  fs::remove(out);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(BenchCli, InvalidInputExitsTwo) {
  std::string out;
  EXPECT_EQ(runCli("--planners POSH,Nope --runs 1", &out), 2);
  EXPECT_NE(out.find("valid planners"), std::string::npos) << out;
  EXPECT_EQ(runCli("--set bogus=1 --runs 1", &out), 2);
  EXPECT_NE(out.find("bogus"), std::string::npos) << out;
  EXPECT_EQ(runCli("--runs zero", &out), 2);
  EXPECT_EQ(runCli("--first-run -3", &out), 2);
  EXPECT_EQ(runCli("--json /nonexistent/dir/b.json", &out), 2);
  EXPECT_NE(out.find("/nonexistent/dir"), std::string::npos) << out;

  const fs::path bad =
      fs::temp_directory_path() / ("posh_bad_scene_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(bad) << "name: bad\nworkspace: {dimension: 2, lower: [0, 0], upper: [1, 1]}\n"
                        "robot: {radius: -1}\n";
  EXPECT_EQ(runCli("--scenes " + bad.string(), &out), 2);
  EXPECT_NE(out.find(bad.string() + ":"), std::string::npos) << out;
  fs::remove(bad);

  const fs::path cfg =
      fs::temp_directory_path() / ("posh_bad_cfg_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(cfg) << "# settings\nPOSH: {chainz: 2}\n";
  EXPECT_EQ(runCli("--config " + cfg.string() + " --runs 1", &out), 2);
  EXPECT_NE(out.find(cfg.string() + ":2:"), std::string::npos) << out;
  fs::remove(cfg);
}

TEST(BenchCli, StartInCollisionIsSkippedOrStrictStops) {
  const fs::path blocked =
      fs::temp_directory_path() / ("posh_blocked_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(blocked) << "name: blocked\n"
                            "workspace: {dimension: 2, lower: [0, 0], upper: [10, 10]}\n"
                            "robot: {radius: 0.5, max_speed: 2.0}\n"
                            "start: [5, 5]\ngoal: [9, 9]\nhorizon: {duration: 2, dt: 0.5}\n"
                            "obstacles:\n"
                            "  - {name: rock, shape: circle, radius: 1, center: [5, 5.5]}\n";
  const std::string scenes = "--scenes " + blocked.string() + " scenes/multi_obstacle.yaml ";
  std::string out;
  EXPECT_EQ(runCli(scenes + "--planners GPMP2 --runs 1 --budget 0.05 --quiet", &out), 0) << out;
  EXPECT_NE(out.find("Skipped 1 scene (start in collision at t = 0)"), std::string::npos) << out;
  EXPECT_NE(out.find("- blocked: the start is in collision"), std::string::npos) << out;
  EXPECT_NE(out.find("## multi_obstacle"), std::string::npos) << out;
  EXPECT_EQ(runCli(scenes + "--planners GPMP2 --runs 1 --budget 0.05 --quiet --strict", &out), 2);
  EXPECT_NE(out.find("scene blocked: the start is in collision at t = 0"), std::string::npos)
      << out;
  fs::remove(blocked);
}

}  // namespace

// A planner that cannot plan on a scene (ORCA is 2D only) is an input error before any episode
// runs, naming planner, scene and reason, not a run stopped halfway by its third failed step.
TEST(Benchmark, APlannerThatCannotPlanOnASceneIsRefusedUpFront) {
  bench::BenchOptions o;
  o.scenes = {std::make_shared<const posh::scene::Scene>(
      posh::scene::loadScene(std::string(POSH_SOURCE_DIR) + "/scenes/pillars_3d.yaml"))};
  o.planners = {"GPMP2", "ORCA"};
  o.runs = 1;
  o.limit = false;
  expectError([&] { bench::runBenchmark(o); },
              {"planner ORCA cannot plan on scene pillars_3d (3D)", "2D"});
  o.planners = {"GPMP2"};  // the graph planners plan in 3D
  EXPECT_EQ(bench::runBenchmark(o).episodes.size(), 1u);
}
