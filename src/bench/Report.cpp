#include "posh/bench/Report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <initializer_list>
#include <numeric>
#include <sstream>
#include <utility>

#include <ompl/config.h>
#include <ompl/tools/benchmark/MachineSpecs.h>

#include "posh/scene/Scene.h"
#include "posh/util/JsonWriter.h"

namespace posh::bench {

namespace {

// ---- formatting -------------------------------------------------------------------------------

std::string fixed(double v, int digits) {
  if (!std::isfinite(v)) return "-";
  if (std::fabs(v) < 0.5 * std::pow(10.0, -digits)) v = 0.0;  // no "-0.00"
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, v);
  return buffer;
}

// Ten significant digits: the metrics are means over runs, far coarser than that.
constexpr int kJsonDigits = 10;

void jsonEntry(util::JsonWriter& j, const Aggregate& a) {
  using Metric = std::pair<const char*, double Aggregate::*>;
  const auto metrics = [&](std::initializer_list<Metric> list) {
    for (const auto& [key, member] : list) j.key(key).value(a.*member, kJsonDigits);
  };
  j.beginObject();
  j.key("planner").value(a.planner);
  j.key("scene").value(a.scene);
  j.key("runs").value(a.runs);
  metrics({{"success_rate", &Aggregate::success_rate},
           {"collision_intensity", &Aggregate::collision_intensity},
           {"distance", &Aggregate::distance},
           {"homotopy_switches", &Aggregate::homotopy_switches},
           {"time_first_ms", &Aggregate::time_first_ms},
           {"time_step_ms", &Aggregate::time_step_ms},
           {"time_step_p95_ms", &Aggregate::time_step_p95_ms},
           {"feasible_rate", &Aggregate::feasible_rate},
           {"limit_time_to_goal", &Aggregate::limit_time_to_goal}});
  j.key("extra").beginObject();
  j.key("feasible_runs").value(a.feasible_runs);
  metrics({{"limit_undecided_rate", &Aggregate::limit_undecided_rate},
           {"success_among_feasible", &Aggregate::success_among_feasible},
           {"time_to_goal_ratio", &Aggregate::time_to_goal_ratio},
           {"limit_ms", &Aggregate::limit_ms},
           {"episode_ms", &Aggregate::episode_ms}});
  j.key("successes").value(a.successes);
  j.key("collided_runs").value(a.collided_runs);
  j.key("collided_unseen_runs").value(a.collided_unseen_runs);
  metrics({{"collision_intensity_all_runs", &Aggregate::collision_intensity_all},
           {"time_to_goal", &Aggregate::time_to_goal},
           {"min_clearance", &Aggregate::min_clearance},
           {"infeasible_steps", &Aggregate::infeasible_steps},
           {"fallback_steps", &Aggregate::fallback_steps},
           {"rescue_steps", &Aggregate::rescue_steps},
           {"steps", &Aggregate::steps}});
  j.endObject();
  j.endObject();
}

// ---- Markdown ---------------------------------------------------------------------------------

enum class Best { Max, Min, None };

struct Row {
  std::string name;
  Best best;
  std::function<double(const Aggregate&)> key;  // compared, after rounding to the shown digits
  std::function<std::string(const Aggregate&)> text;
  int digits;
};

std::vector<Row> paperRows() {
  return {
      {"Success Rate (%)", Best::Max, [](const Aggregate& a) { return 100.0 * a.success_rate; },
       [](const Aggregate& a) { return fixed(100.0 * a.success_rate, 1); }, 1},
      {"Collision Intensity (%)", Best::Min,
       [](const Aggregate& a) { return a.collision_intensity; },
       [](const Aggregate& a) { return fixed(a.collision_intensity, 2); }, 2},
      {"Distance (m)", Best::Min, [](const Aggregate& a) { return a.distance; },
       [](const Aggregate& a) { return fixed(a.distance, 2); }, 2},
      {"Homotopy Switches", Best::Max, [](const Aggregate& a) { return a.homotopy_switches; },
       [](const Aggregate& a) { return fixed(a.homotopy_switches, 2); }, 2},
      {"Avg. Comp. Time (ms) at t=0", Best::Min, [](const Aggregate& a) { return a.time_first_ms; },
       [](const Aggregate& a) { return fixed(a.time_first_ms, 1); }, 1},
      {"Comp. Time (ms) at t>0, median (p95)", Best::Min,
       [](const Aggregate& a) { return a.time_step_ms; },
       [](const Aggregate& a) {
         return fixed(a.time_step_ms, 1) + " (" + fixed(a.time_step_p95_ms, 1) + ")";
       },
       1},
      // Beyond the paper: not bolded.
      {"*Collision Intensity, all runs (%)*", Best::None, nullptr,
       [](const Aggregate& a) { return fixed(a.collision_intensity_all, 2); }, 2},
      {"*Time to Goal (s), successes*", Best::None, nullptr,
       [](const Aggregate& a) { return fixed(a.time_to_goal, 2); }, 2},
      {"*Collided runs (first hit unseen when planned)*", Best::None, nullptr,
       [](const Aggregate& a) {
         return std::to_string(a.collided_runs) + " (" + std::to_string(a.collided_unseen_runs) +
                ")";
       },
       0},
      {"*Min. Clearance (m)*", Best::None, nullptr,
       [](const Aggregate& a) { return fixed(a.min_clearance, 2); }, 2},
      {"*Infeasible Steps*", Best::None, nullptr,
       [](const Aggregate& a) { return fixed(a.infeasible_steps, 2); }, 2},
      // The limit (bench/Limit.h): the same for every planner of a set.
      {"*Feasible (limit) (%)*", Best::None, nullptr,
       [](const Aggregate& a) { return fixed(100.0 * a.feasible_rate, 1); }, 1},
      {"*Limit undecided (%)*", Best::None, nullptr,
       [](const Aggregate& a) { return fixed(100.0 * a.limit_undecided_rate, 1); }, 1},
      {"*Success among feasible (%)*", Best::None, nullptr,
       [](const Aggregate& a) { return fixed(100.0 * a.success_among_feasible, 1); }, 1},
      {"*Earliest arrival (limit) (s)*", Best::None, nullptr,
       [](const Aggregate& a) { return fixed(a.limit_time_to_goal, 2); }, 2},
      {"*Time to goal / earliest arrival, successes*", Best::None, nullptr,
       [](const Aggregate& a) { return fixed(a.time_to_goal_ratio, 2); }, 2},
  };
}

double rounded(double v, int digits) {
  const double scale = std::pow(10.0, digits);
  return std::round(v * scale) / scale;
}

void setTable(std::ostringstream& md, const std::vector<Aggregate>& columns) {
  md << "| Metric |";
  for (const auto& a : columns) md << " " << a.planner << " |";
  md << "\n|---:|";
  for (std::size_t i = 0; i < columns.size(); ++i) md << ":---:|";
  md << "\n";
  for (const auto& row : paperRows()) {
    double best = 0.0;
    bool have_best = false;
    if (row.best != Best::None && columns.size() > 1) {
      for (const auto& a : columns) {
        const double v = rounded(row.key(a), row.digits);
        if (!std::isfinite(v)) continue;
        if (!have_best || (row.best == Best::Max ? v > best : v < best)) best = v;
        have_best = true;
      }
    }
    md << "| " << row.name << " |";
    for (const auto& a : columns) {
      const bool bold = have_best && rounded(row.key(a), row.digits) == best;
      md << " " << (bold ? "**" : "") << row.text(a) << (bold ? "**" : "") << " |";
    }
    md << "\n";
  }
}

// ---- OMPL log ---------------------------------------------------------------------------------

std::string token(std::string s) {
  for (char& c : s) {
    if (std::isspace(static_cast<unsigned char>(c))) c = '_';
  }
  return s.empty() ? std::string("unnamed") : s;
}

std::string logValue(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return "inf";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.10g", v);
  return buffer;
}

std::string oneLine(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  return s;
}

}  // namespace

std::string toJson(const BenchResult& result) {
  // One aggregate per line, so the file diffs well between runs.
  util::JsonWriter j(util::JsonWriter::Style::Spaced);
  j.beginObject();
  j.key("runs_per_scene").value(result.runs);
  const auto list = [&j](const char* name, const std::vector<Aggregate>& aggregates) {
    j.lineBreak(1).key(name).beginArray();
    for (const auto& a : aggregates) jsonEntry(j.lineBreak(2), a);
    j.lineBreak(1).endArray();
  };
  list("results", perScene(result));
  list("totals", totals(result));
  j.lineBreak(1).key("skipped_scenes").value(static_cast<int>(result.skipped.size()));
  j.lineBreak(1).key("skipped").beginArray();
  for (const auto& skip : result.skipped) {
    j.lineBreak(2).beginObject();
    j.key("scene").value(skip.scene);
    j.key("reason").value(skip.reason);
    j.endObject();
  }
  j.lineBreak(1).endArray();
  j.endObject();
  return j.str() + "\n";
}

std::string toMarkdown(const BenchResult& result) {
  std::ostringstream md;
  md << "# POSH benchmark\n\n"
     << result.runs << " Monte-Carlo runs per scene and planner (run r of every planner on the "
     << "same world"
     << (result.first_run != 0 ? "; run indices " + std::to_string(result.first_run) + " to " +
                                     std::to_string(result.first_run + result.runs - 1)
                               : std::string())
     << "), planning budget " << fixed(result.budget, 3) << " s per step, " << result.threads
     << " thread" << (result.threads == 1 ? "" : "s") << ", " << fixed(result.wall_seconds, 1)
     << " s wall time, started " << result.started << ".\n\n"
     << "Collision intensity: mean over the runs that collided (0 if none), as in the paper. "
     << "Computation time at t>0: median (95th percentile) over all steps of all runs. Bold: "
     << "the best value (success rate and homotopy switches highest, the rest lowest), as the "
     << "paper bolds. Rows in italics are beyond the paper.\n\n";
  if (!result.limits.empty()) {
    double limit_ms = 0.0, episode_ms = 0.0;
    for (const auto& l : result.limits) limit_ms += l.wall_ms;
    for (const auto& e : result.episodes) episode_ms += 1000.0 * e.wall_seconds;
    md << "Feasible (limit): a collision-free trajectory exists for the episode's world (a "
       << "space-time search with the true obstacle motion, the speed limit, the episode's "
       << "collision samples and goal tolerance, no noise; conservative: a feasible verdict is "
       << "proven; undecided: not found and not proven impossible by the optimistic bound). "
       << "Earliest arrival: its earliest time within the goal tolerance. Cost: "
       << fixed(limit_ms / static_cast<double>(result.limits.size()), 1)
       << " ms per (scene, run) against "
       << fixed(episode_ms / static_cast<double>(std::max<std::size_t>(1, result.episodes.size())),
                1)
       << " ms per episode (means).\n\n";
  }
  if (!result.skipped.empty()) {
    md << "Skipped " << result.skipped.size() << " scene" << (result.skipped.size() == 1 ? "" : "s")
       << " (start in collision at t = 0):\n\n";
    for (const auto& skip : result.skipped) md << "- " << skip.scene << ": " << skip.reason << "\n";
    md << "\n";
  }
  md << "Planner parameters (config and command line):\n\n";
  for (const auto& p : result.planners) {
    md << "- " << p.label << (p.label != p.planner ? " (" + p.planner + ")" : std::string())
       << ": ";
    std::string list;
    for (const auto& [k, v] : p.parameters) list += (list.empty() ? "" : ", ") + k + "=" + v;
    md << (list.empty() ? std::string("defaults") : list);
    const auto prediction = p.settings.find("prediction");
    if (prediction != p.settings.end() && prediction->second == "oracle") {
      md << " -- **oracle ceiling**: plans against the true future obstacle poses, which no robot "
            "knows";
    }
    md << "\n";
  }
  md << "\n";

  for (const auto& set : sceneSets(result)) {
    md << "## " << set.name << " " << sceneSetRunsText(result, set) << "\n\n";
    setTable(md, sceneSetAggregates(result, set));
    md << "\n";
  }

  md << "## Per scene\n\n"
     << "| Scene | Planner | Success (%) | Coll. Int. (%) | Distance (m) | Hom. Switches | "
        "t=0 (ms) | t>0 median (p95) (ms) | Time to Goal (s) | Min. Clearance (m) | "
        "Infeasible Steps | Feasible (limit) (%) | Success among feasible (%) | "
        "Earliest Arrival (s) |\n"
     << "|:---|:---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& a : perScene(result)) {
    md << "| " << a.scene << " | " << a.planner << " | " << fixed(100.0 * a.success_rate, 1)
       << " | " << fixed(a.collision_intensity, 2) << " | " << fixed(a.distance, 2) << " | "
       << fixed(a.homotopy_switches, 2) << " | " << fixed(a.time_first_ms, 1) << " | "
       << fixed(a.time_step_ms, 1) << " (" << fixed(a.time_step_p95_ms, 1) << ") | "
       << fixed(a.time_to_goal, 2) << " | " << fixed(a.min_clearance, 2) << " | "
       << fixed(a.infeasible_steps, 2) << " | " << fixed(100.0 * a.feasible_rate, 1) << " | "
       << fixed(100.0 * a.success_among_feasible, 1) << " | " << fixed(a.limit_time_to_goal, 2)
       << " |\n";
  }
  return md.str();
}

std::vector<SceneSetGroup> sceneSets(const BenchResult& result) {
  std::vector<SceneSetGroup> sets;
  for (std::size_t s = 0; s < result.scenes.size(); ++s) {
    const std::string name = sceneSet(result.scenes[s]);
    auto it = std::find_if(sets.begin(), sets.end(),
                           [&](const SceneSetGroup& g) { return g.name == name; });
    if (it == sets.end()) it = sets.insert(sets.end(), SceneSetGroup{name, {}});
    it->scenes.push_back(s);
  }
  return sets;
}

std::string sceneSetRunsText(const BenchResult& result, const SceneSetGroup& set) {
  // A set of scenes counts episodes (scenes x runs), one scene its runs.
  const std::size_t n = set.scenes.size();
  const auto runs = static_cast<std::size_t>(result.runs);
  const std::string runs_text = std::to_string(runs) + (runs == 1 ? " run" : " runs");
  if (n > 1 || (n == 1 && set.name != result.scenes.at(set.scenes[0]))) {
    return "(" + std::to_string(n) + (n == 1 ? " scene" : " scenes") + " \u00d7 " + runs_text +
           " = " + std::to_string(n * runs) + (n * runs == 1 ? " episode" : " episodes") +
           " per planner)";
  }
  return "(" + runs_text + " per planner)";
}

std::vector<Aggregate> sceneSetAggregates(const BenchResult& result, const SceneSetGroup& set) {
  std::vector<Aggregate> columns;
  for (std::size_t p = 0; p < result.planners.size(); ++p) {
    columns.push_back(aggregate(result, p, set.scenes, set.name));
  }
  return columns;
}

std::string toOmplLog(const BenchResult& result, std::size_t scene) {
  const scene::Scene* sc = result.scene_data.at(scene).get();
  const int layers = sc ? sc->horizon.layers() : 0;
  std::ostringstream log;
  log << "OMPL version " << OMPL_MAJOR_VERSION << "." << OMPL_MINOR_VERSION << "."
      << OMPL_PATCH_VERSION << "\n";
  log << "Experiment " << token(result.scenes.at(scene)) << "\n";
  log << "3 experiment properties\n"
      << "step_budget REAL = " << logValue(result.budget) << "\n"
      << "steps_per_run INTEGER = " << layers << "\n"
      << "threads INTEGER = " << result.threads << "\n";
  log << "Running on " << token(ompl::machine::getHostname()) << "\n";
  log << "Starting at " << result.started << "\n";
  log << "<<<|\n"
      << "POSH online benchmark: each run is one online episode (run index = Monte-Carlo seed), "
      << "replanning every step.\n";
  if (sc) {
    log << oneLine(scene::describe(*sc)) << "\n";
    if (!sc->source_file.empty()) log << "scene file: " << oneLine(sc->source_file) << "\n";
  }
  log << "|>>>\n";
  std::string cpu = ompl::machine::getCPUInfo();
  log << "<<<|\n" << cpu << (cpu.empty() || cpu.back() == '\n' ? "" : "\n") << "|>>>\n";
  log << (sc ? sc->seed : 0) << " is the random seed\n";
  log << logValue(result.budget * layers) << " seconds per run\n";
  log << "0 MB per run\n";
  log << result.runs << " runs per planner\n";
  double total = 0.0;
  for (std::size_t p = 0; p < result.planners.size(); ++p) {
    for (int r = 0; r < result.runs; ++r) {
      total += result.at(scene, p, static_cast<std::size_t>(r)).wall_seconds;
    }
  }
  log << logValue(total) << " seconds spent to collect the data\n";
  log << "0 enum types\n";
  log << result.planners.size() << " planners\n";
  static const char* kProperties[] = {"time REAL",
                                      "solved BOOLEAN",
                                      "success BOOLEAN",
                                      "collided BOOLEAN",
                                      "reached_goal BOOLEAN",
                                      "collision_intensity REAL",
                                      "distance REAL",
                                      "homotopy_switches INTEGER",
                                      "time_first_ms REAL",
                                      "time_step_median_ms REAL",
                                      "time_step_p95_ms REAL",
                                      "time_to_goal REAL",
                                      "min_clearance REAL",
                                      "infeasible_steps INTEGER",
                                      "steps INTEGER",
                                      "final_goal_distance REAL",
                                      "run_index INTEGER",
                                      "episode_time REAL"};
  for (std::size_t p = 0; p < result.planners.size(); ++p) {
    const PlannerSpec& spec = result.planners[p];
    log << "geometric_" << token(spec.label) << "\n";
    log << spec.settings.size() << " common properties\n";
    for (const auto& [k, v] : spec.settings) log << k << " = " << oneLine(v) << "\n";
    log << sizeof(kProperties) / sizeof(kProperties[0]) << " properties for each run\n";
    for (const char* prop : kProperties) log << prop << "\n";
    log << result.runs << " runs\n";
    for (int r = 0; r < result.runs; ++r) {
      const EpisodeOutcome& e = result.at(scene, p, static_cast<std::size_t>(r));
      const auto& m = e.metrics;
      const double planning_ms =
          m.time_first_ms + std::accumulate(m.step_times_ms.begin(), m.step_times_ms.end(), 0.0);
      const std::vector<std::string> values = {
          logValue(planning_ms / 1000.0),
          m.success ? "1" : "0",
          m.success ? "1" : "0",
          m.collided ? "1" : "0",
          m.reached_goal ? "1" : "0",
          logValue(m.collision_intensity),
          logValue(m.distance),
          std::to_string(m.homotopy_switches),
          logValue(m.time_first_ms),
          logValue(m.time_step_median_ms),
          logValue(m.time_step_p95_ms),
          m.time_to_goal >= 0 ? logValue(m.time_to_goal) : std::string("nan"),
          logValue(m.min_clearance),
          std::to_string(m.infeasible_steps),
          std::to_string(m.steps),
          logValue(m.final_goal_distance),
          std::to_string(e.run),
          logValue(e.wall_seconds)};
      for (const auto& v : values) log << v << "; ";
      log << "\n";
    }
    log << ".\n";
  }
  return log.str();
}

std::string omplLogPath(const std::string& path, const std::string& scene, std::size_t scenes) {
  const std::string marker = "{scene}";
  const auto at = path.find(marker);
  if (at != std::string::npos) {
    return path.substr(0, at) + token(scene) + path.substr(at + marker.size());
  }
  if (scenes <= 1) return path;
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash) ||
      dot == (slash == std::string::npos ? 0 : slash + 1)) {
    return path + "." + token(scene);
  }
  return path.substr(0, dot) + "." + token(scene) + path.substr(dot);
}

}  // namespace posh::bench
