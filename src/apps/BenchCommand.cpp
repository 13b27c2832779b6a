// posh bench [--scenes FILE...] [--family F,... [--seeds A:B]] [--planners A,B,...] [--runs N]
//            [--first-run K] [--threads N]
//            [--budget S]
//            [--set key=value ...] [--config FILE] [--json FILE] [--markdown FILE]
//            [--ompl-log FILE] [--plots DIR] [--strict] [--no-limit] [--shard K/N]
// posh bench merge A.json B.json ... --json OUT [--markdown OUT] [--plots DIR]
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <thread>

#include <ompl/util/Console.h>

#include "CliUtil.h"
#include "Commands.h"
#include "posh/bench/BenchConfig.h"
#include "posh/bench/Benchmark.h"
#include "posh/bench/Report.h"
#include "posh/bench/Shards.h"
#include "posh/scene/SceneFamilies.h"
#include "posh/scene/SceneLoader.h"
#include "posh/scene/TrackImport.h"
#include "posh/viz/BenchPlots.h"

namespace posh::apps {

namespace {

namespace fs = std::filesystem;

const char* kBenchUsage =
    "usage: posh bench [--scenes FILE...] [--family F,... [--seeds A:B]]\n"
    "                  [--planners A,B,...] [--runs N] [--first-run K]\n"
    "                  [--threads N] [--budget SECONDS] [--set key=value ...]\n"
    "                  [--config FILE | --no-config] [--json FILE] [--markdown FILE]\n"
    "                  [--ompl-log FILE] [--plots DIR] [--windows SECONDS [--window-step S]]\n"
    "                  [--strict] [--no-limit] [--shard K/N] [--quiet] [--verbose]\n"
    "       posh bench merge SHARD.json... --json FILE [--markdown FILE] [--plots DIR]\n"
    "  Monte-Carlo benchmark (docs/design.md §9): every scene x planner x run r online\n"
    "  episode, run r of every planner on the same world (obstacle motion and noise), spread\n"
    "  over threads. Prints the paper's tables (Markdown) at the end.\n"
    "  --scenes     scene files (default: scenes/narrow_passage.yaml, scenes/forest_*.yaml and\n"
    "               scenes/tracks/building_recording.yaml when no --family is given either)\n"
    "  --family     generated scene families (forest, passage, crossing, route: 50 m;\n"
    "               comma-separated), one scene per seed, made in memory as\n"
    "               `posh scene FAMILY --seed S` makes them; tables pool each family\n"
    "  --seeds      seeds of --family, A:B inclusive (default 0:19); tune on seeds >= 1000\n"
    "  --planners   planner names or variants of the config (default POSH,GPMP2,GPMPGraph)\n"
    "  --runs       Monte-Carlo runs per scene and planner (default 10)\n"
    "  --first-run  run index of the first run (default 0): runs K .. K+N-1, other worlds\n"
    "               than the default ones (tune on one range of runs, report on another)\n"
    "  --threads    worker threads (default: hardware concurrency)\n"
    "  --budget     planning budget per step [s] (default 0.5)\n"
    "  --set        key=value for every selected planner that has the parameter, or\n"
    "               PLANNER.key=value for one; applied after the config\n"
    "  --config     planner settings (default config/bench.yaml if present)\n"
    "  --json       aggregate metrics as JSON\n"
    "  --markdown   the tables as a Markdown file\n"
    "  --ompl-log   OMPL benchmark log for ompl_benchmark_statistics / Planner Arena, one\n"
    "               experiment per scene: with several scenes FILE gets .<scene> before its\n"
    "               extension (or put {scene} in FILE)\n"
    "  --plots      SVG bar charts of the tables into DIR (created if missing): per scene set\n"
    "               <set>_success, _collision_intensity, _time_step (median, p95 whisker)\n"
    "               and _time_first .svg, and DIR/index.html showing them all\n"
    "  --windows    cut every scene with recorded tracks into time windows of SECONDS, one\n"
    "               scene NAME_wKKK per window start (k * --window-step, default SECONDS):\n"
    "               a recording gives as many worlds as it has windows (use --runs 1 for\n"
    "               one episode per window); the tables group them as the NAME family\n"
    "  --strict     stop with an error at a scene whose start is in collision at t = 0\n"
    "               (default: skip it, counted and named in the tables and the JSON)\n"
    "  --no-limit   do not compute the limit (the feasible row: whether a collision-free\n"
    "               trajectory exists in each episode's world, and its earliest arrival)\n"
    "  --shard      run shard K of N (K from 0): the episodes whose index is K modulo N\n"
    "               (scene-major, then planner, then run); needs --json, which then holds\n"
    "               the shard's episodes for `posh bench merge` (Slurm arrays, GNU parallel)\n"
    "  merge        combine the --json files of shards of one campaign into the outputs of\n"
    "               the unsharded run (tables on stdout, --json, --markdown, --plots)\n"
    "  --quiet      no progress lines on stderr\n"
    "  --verbose    OMPL's messages (off by default)\n"
    "exit codes: 0 benchmark ran, 1 runtime failure, 2 invalid input\n";

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(text);
  while (std::getline(in, item, separator)) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

std::vector<std::string> defaultScenes() {
  std::vector<std::string> out;
  const fs::path dir("scenes");
  std::error_code ec;
  if (fs::is_regular_file(dir / "narrow_passage.yaml", ec)) {
    out.push_back((dir / "narrow_passage.yaml").string());
  }
  std::vector<std::string> forest;
  if (fs::is_directory(dir, ec)) {
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
      const std::string name = entry.path().filename().string();
      if (entry.is_regular_file(ec) && name.rfind("forest_", 0) == 0 && name.size() > 12 &&
          name.compare(name.size() - 5, 5, ".yaml") == 0) {
        forest.push_back(entry.path().string());
      }
    }
  }
  std::sort(forest.begin(), forest.end());
  out.insert(out.end(), forest.begin(), forest.end());
  // The recorded building crossing: one long episode (180 s horizon, 14 m) that shows whether
  // a planner arrives when it can or when the horizon ends.
  if (fs::is_regular_file(dir / "tracks" / "building_recording.yaml", ec)) {
    out.push_back((dir / "tracks" / "building_recording.yaml").string());
  }
  return out;
}

/// Creates `dir` if missing and checks a file can be made in it. @throws UsageError.
void checkWritableFolder(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir)) {
    throw UsageError("cannot create folder " + dir + " for --plots" +
                     (ec ? ": " + ec.message() : std::string()));
  }
  const fs::path probe = fs::path(dir) / ".posh_bench_write_test";
  const bool ok = static_cast<bool>(std::ofstream(probe));
  fs::remove(probe, ec);
  if (!ok) throw UsageError("folder " + dir + " for --plots is not writable");
}

/// The tables (stdout), --json, --markdown and --plots of a whole result.
int writeOutputs(const bench::BenchResult& result, const std::string& json,
                 const std::string& markdown, const std::string& plots) {
  const std::string md = bench::toMarkdown(result);
  std::cout << md;
  if (!json.empty()) {
    writeFile(json, bench::toJson(result));
    std::cout << "\njson: " << json << "\n";
  }
  if (!markdown.empty()) {
    writeFile(markdown, md);
    std::cout << "markdown: " << markdown << "\n";
  }
  if (!plots.empty()) {
    try {
      const auto files = viz::writeBenchPlots(result, plots);
      std::cout << "plots: " << files.size() - 1 << " charts, " << files.back() << "\n";
    } catch (const std::runtime_error& e) {
      std::cerr << "posh bench: " << e.what() << "\n";
      return 1;
    }
  }
  return 0;
}

// posh bench merge SHARD.json... --json OUT [--markdown OUT] [--plots DIR]
int mergeCommand(const Args& args) {
  if (!args.empty() && (args[0] == "--help" || args[0] == "-h")) {
    std::cout << kBenchUsage;
    return 0;
  }
  std::vector<std::string> files;
  std::string json, markdown, plots;
  try {
    ArgParser()
        .positional([&](const std::string& f) { files.push_back(f); })
        .option("--json", json)
        .option("--markdown", markdown)
        .option("--plots", plots)
        .parse(args);
    if (files.empty()) throw UsageError("merge needs the shard files");
    if (json.empty()) throw UsageError("merge needs --json FILE");
    for (const std::string* out : {&json, &markdown}) requireOutputFolder(*out);
    if (!plots.empty()) checkWritableFolder(plots);
  } catch (const UsageError& e) {
    std::cerr << "posh bench merge: " << e.what() << "\n" << kBenchUsage;
    return 2;
  }
  std::vector<bench::ShardText> shards;
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    if (!in) {
      std::cerr << "posh bench merge: cannot read " << f << "\n";
      return 2;
    }
    std::ostringstream text;
    text << in.rdbuf();
    shards.push_back({f, text.str()});
  }
  bench::BenchResult result;
  try {
    result = bench::mergeShards(shards);
  } catch (const bench::BenchError& e) {
    std::cerr << "posh bench merge: " << e.what() << "\n";
    return 2;
  }
  const int rc = writeOutputs(result, json, markdown, plots);
  std::cout << "merged " << files.size() << " shard file(s), " << result.episodes.size()
            << " episodes\n";
  return rc;
}

}  // namespace

int benchCommand(const Args& args) {
  if (!args.empty() && (args[0] == "--help" || args[0] == "-h")) {
    std::cout << kBenchUsage;
    return 0;
  }
  if (!args.empty() && args[0] == "merge") return mergeCommand(Args(args.begin() + 1, args.end()));
  bench::BenchOptions options;
  std::vector<std::string> scene_files, families;
  std::uint64_t seed_first = 0, seed_last = 19;
  std::string config_file, json, markdown, ompl_log, plots;
  bool no_config = false, quiet = false, verbose = false, sharded = false;
  bool strict = false, no_limit = false;
  double window_length = 0.0, window_step = 0.0;
  try {
    ArgParser()
        .flag("--quiet", quiet)
        .flag("--verbose", verbose)
        .flag("--no-config", no_config)
        .flag("--strict", strict)
        .flag("--no-limit", no_limit)
        .list("--scenes", "FILE", [&](const std::string& f) { scene_files.push_back(f); })
        .option("--planners",
                [&](const std::string& v) {
                  options.planners = split(v, ',');
                  if (options.planners.empty()) {
                    throw UsageError("--planners needs at least one name");
                  }
                })
        .option("--runs",
                [&](const std::string& v) {
                  options.runs = static_cast<int>(parseCountIn("--runs", v, 1, 100000));
                })
        .option("--family",
                [&](const std::string& v) {
                  for (const auto& f : split(v, ',')) {
                    const auto valid = scene::sceneFamilies();
                    if (std::find(valid.begin(), valid.end(), f) == valid.end()) {
                      std::string names;
                      for (const auto& n : valid) names += (names.empty() ? "" : ", ") + n;
                      throw UsageError("unknown --family '" + f + "'; valid: " + names);
                    }
                    families.push_back(f);
                  }
                  if (families.empty()) throw UsageError("--family needs at least one name");
                })
        .option("--seeds",
                [&](const std::string& v) {
                  const auto colon = v.find(':');
                  if (colon == std::string::npos) {
                    throw UsageError("--seeds must be A:B, got '" + v + "'");
                  }
                  seed_first = parseCount("--seeds", v.substr(0, colon));
                  seed_last = parseCount("--seeds", v.substr(colon + 1));
                  if (seed_last < seed_first || seed_last - seed_first >= 10000) {
                    throw UsageError("--seeds A:B needs A <= B and at most 10000 seeds");
                  }
                })
        .option("--first-run",
                [&](const std::string& v) {
                  const auto n = parseCount("--first-run", v);
                  if (n > 1000000000) throw UsageError("--first-run must be at most 1000000000");
                  options.first_run = static_cast<std::uint64_t>(n);
                })
        .option("--threads",
                [&](const std::string& v) {
                  options.threads = static_cast<unsigned>(parseCountIn("--threads", v, 1, 1024));
                })
        .option("--budget",
                [&](const std::string& v) { options.budget = parseSeconds("--budget", v); })
        .option("--set",
                [&](const std::string& v) {
                  options.parameters.push_back(parseAssignment("--set", v));
                })
        .option("--config", config_file)
        .option("--json", json)
        .option("--markdown", markdown)
        .option("--ompl-log", ompl_log)
        .option("--plots", plots)
        .option("--shard",
                [&](const std::string& v) {
                  try {
                    const bench::ShardSpec shard = bench::parseShard(v);
                    options.shard_index = shard.index;
                    options.shard_count = shard.count;
                    sharded = true;
                  } catch (const bench::BenchError& e) {
                    throw UsageError(e.what());
                  }
                })
        .option("--windows",
                [&](const std::string& v) { window_length = parsePositive("--windows", v); })
        .option("--window-step",
                [&](const std::string& v) { window_step = parsePositive("--window-step", v); })
        .parse(args);
    if (no_config && !config_file.empty()) {
      throw UsageError("--config and --no-config exclude each other");
    }
    if (sharded && json.empty()) throw UsageError("--shard needs --json FILE for the shard");
    if (sharded && (!markdown.empty() || !plots.empty() || !ompl_log.empty())) {
      throw UsageError("--shard writes only --json; `posh bench merge` makes the tables and plots");
    }
    // Outputs are written after the whole run: check their folders now.
    for (const std::string* out : {&json, &markdown, &ompl_log}) requireOutputFolder(*out);
    if (!plots.empty()) checkWritableFolder(plots);
    if (scene_files.empty() && families.empty()) {
      scene_files = defaultScenes();
      if (scene_files.empty()) {
        throw UsageError(
            "no --scenes given and no scenes/narrow_passage.yaml or scenes/forest_*.yaml in the "
            "current directory");
      }
    }
  } catch (const UsageError& e) {
    std::cerr << "posh bench: " << e.what() << "\n" << kBenchUsage;
    return 2;
  }
  options.strict = strict;
  options.limit = !no_limit;
  if (options.threads == 0) options.threads = std::max(1u, std::thread::hardware_concurrency());
  // Before the planners are probed: OMPL reports every parameter it sets at debug level, and
  // sampling planners an error at every step whose measured start is in collision (the
  // metrics record that).
  ompl::msg::setLogLevel(verbose ? ompl::msg::LOG_INFO : ompl::msg::LOG_NONE);

  try {
    for (const auto& file : scene_files) {
      scene::Scene s = scene::loadScene(file);
      if (window_length > 0) {
        for (auto& w :
             scene::trackWindows(s, window_length, window_step > 0 ? window_step : window_length)) {
          options.scenes.push_back(std::make_shared<const scene::Scene>(std::move(w)));
        }
      } else {
        options.scenes.push_back(std::make_shared<const scene::Scene>(std::move(s)));
      }
    }
    for (const auto& family : families) {
      for (std::uint64_t seed = seed_first; seed <= seed_last; ++seed) {
        scene::Scene s = scene::generateFamilyScene(family, seed);
        scene::validateScene(s);
        options.scenes.push_back(std::make_shared<const scene::Scene>(std::move(s)));
      }
    }
  } catch (const scene::SceneError& e) {
    std::cerr << "error " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "posh bench: " << e.what() << "\n";
    return 2;
  }
  try {
    if (config_file.empty() && !no_config && fs::is_regular_file("config/bench.yaml")) {
      config_file = "config/bench.yaml";
    }
    if (!config_file.empty()) options.config = bench::loadBenchConfig(config_file);
    // Checks planners and parameters now, so a typo fails before any episode runs.
    bench::resolvePlanners(options);
  } catch (const bench::BenchError& e) {
    std::cerr << "posh bench: " << e.what() << "\n";
    return 2;
  }
  if (!quiet) {
    options.progress = &std::cerr;
    std::cerr << "posh bench: " << options.scenes.size() << " scene(s) x "
              << options.planners.size() << " planner(s) x " << options.runs << " run(s) on "
              << options.threads << " thread(s), budget " << options.budget << " s per step"
              << (config_file.empty() ? std::string() : ", config " + config_file) << "\n";
  }
  const auto t0 = std::chrono::steady_clock::now();
  bench::BenchResult result;
  try {
    result = bench::runBenchmark(options);
  } catch (const bench::BenchError& e) {
    std::cerr << "posh bench: " << e.what() << "\n";
    return 2;
  }
  if (sharded) {
    writeFile(json, bench::toShardJson(result));
    std::size_t ran = 0;
    for (const auto& e : result.episodes) ran += e.scene.empty() ? 0 : 1;
    std::cout << "shard " << options.shard_index << "/" << options.shard_count << ": " << ran
              << " of " << result.episodes.size() << " episodes\njson: " << json << "\n";
  } else {
    if (!ompl_log.empty()) {
      for (std::size_t s = 0; s < result.scenes.size(); ++s) {
        const std::string path =
            bench::omplLogPath(ompl_log, result.scenes[s], result.scenes.size());
        writeFile(path, bench::toOmplLog(result, s));
      }
    }
    if (const int rc = writeOutputs(result, json, markdown, plots); rc != 0) return rc;
    if (!ompl_log.empty()) {
      for (std::size_t s = 0; s < result.scenes.size(); ++s) {
        std::cout << "ompl log: "
                  << bench::omplLogPath(ompl_log, result.scenes[s], result.scenes.size()) << "\n";
      }
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "total wall time: " << std::fixed << std::setprecision(1) << wall << " s ("
            << result.episodes.size() << " episodes, " << result.threads << " threads)\n";
  return 0;
}

}  // namespace posh::apps
