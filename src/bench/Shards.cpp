#include "posh/bench/Shards.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "posh/util/JsonWriter.h"

namespace posh::bench {

namespace {

using online::EpisodeMetrics;

constexpr int kFormatVersion = 2;  // 2: limits and skipped scenes
constexpr const char* kFormatKey = "posh_bench_shard";
constexpr std::size_t kMaxShards = 1000000;

// Every field of EpisodeMetrics, in one table each way, so writing and reading cannot drift
// apart: a new metric is one line here.
struct DoubleField {
  const char* key;
  double EpisodeMetrics::*member;
};
struct IntField {
  const char* key;
  int EpisodeMetrics::*member;
};
struct BoolField {
  const char* key;
  bool EpisodeMetrics::*member;
};
const DoubleField kDoubleFields[] = {
    {"collision_intensity", &EpisodeMetrics::collision_intensity},
    {"distance", &EpisodeMetrics::distance},
    {"time_first_ms", &EpisodeMetrics::time_first_ms},
    {"time_step_median_ms", &EpisodeMetrics::time_step_median_ms},
    {"time_step_p95_ms", &EpisodeMetrics::time_step_p95_ms},
    {"time_to_goal", &EpisodeMetrics::time_to_goal},
    {"min_clearance", &EpisodeMetrics::min_clearance},
    {"final_goal_distance", &EpisodeMetrics::final_goal_distance},
};
const IntField kIntFields[] = {
    {"homotopy_switches", &EpisodeMetrics::homotopy_switches},
    {"infeasible_steps", &EpisodeMetrics::infeasible_steps},
    {"fallback_steps", &EpisodeMetrics::fallback_steps},
    {"rescue_steps", &EpisodeMetrics::rescue_steps},
    {"steps", &EpisodeMetrics::steps},
};
const BoolField kBoolFields[] = {
    {"success", &EpisodeMetrics::success},
    {"collided", &EpisodeMetrics::collided},
    {"collided_unseen", &EpisodeMetrics::collided_unseen},
    {"reached_goal", &EpisodeMetrics::reached_goal},
};

// Tripwire: EpisodeMetrics' fields as of the tables above, in its declaration order. A field
// added to EpisodeMetrics changes its size (unless it fits in padding): add it to the tables
// (or shard files would drop it and merged aggregates would miss it), then here.
struct MetricsAsTabled {
  bool success, collided, collided_unseen, reached_goal;
  double collision_intensity, distance;
  int homotopy_switches;
  double time_first_ms, time_step_median_ms, time_step_p95_ms;
  std::vector<double> step_times_ms;
  double time_to_goal, min_clearance;
  int infeasible_steps, fallback_steps, rescue_steps, steps;
  double final_goal_distance;
};
static_assert(sizeof(MetricsAsTabled) == sizeof(EpisodeMetrics),
              "online::EpisodeMetrics changed: update the field tables of the shard files");

// JSON has no NaN or infinity (JsonWriter writes null): those go as strings, so that they read
// back as they were.
void number(util::JsonWriter& j, double v) {
  if (std::isfinite(v)) {
    j.value(v);
  } else {
    j.value(std::isnan(v) ? "nan" : v > 0 ? "inf" : "-inf");
  }
}

void stringMap(util::JsonWriter& j, const std::map<std::string, std::string>& m) {
  j.beginObject();
  for (const auto& [k, v] : m) j.key(k).value(v);
  j.endObject();
}

// ---- reading ----------------------------------------------------------------------------------

class Reader {
 public:
  explicit Reader(std::string name) : name_(std::move(name)) {}

  [[noreturn]] void fail(const YAML::Node& at, const std::string& message) const {
    const int line = at.Mark().line >= 0 ? at.Mark().line + 1 : 0;
    throw BenchError(name_ + ":" + std::to_string(line) + ": " + message);
  }

  YAML::Node field(const YAML::Node& map, const std::string& key, const std::string& where) const {
    if (!map.IsMap()) fail(map, where + " must be an object");
    const YAML::Node n = map[key];
    if (!n) fail(map, where + " has no field '" + key + "'");
    return n;
  }

  std::string text(const YAML::Node& n, const std::string& what) const {
    if (!n.IsScalar()) fail(n, what + " must be a string");
    return n.Scalar();
  }

  double real(const YAML::Node& n, const std::string& what) const {
    if (!n.IsScalar()) fail(n, what + " must be a number");
    const std::string& s = n.Scalar();
    if (s == "nan") return std::numeric_limits<double>::quiet_NaN();
    if (s == "inf") return std::numeric_limits<double>::infinity();
    if (s == "-inf") return -std::numeric_limits<double>::infinity();
    double v = 0.0;
    if (!YAML::convert<double>::decode(n, v) || !std::isfinite(v)) {
      fail(n, what + " must be a number, got '" + s + "'");
    }
    return v;
  }

  std::uint64_t count(const YAML::Node& n, const std::string& what) const {
    std::uint64_t v = 0;
    if (!n.IsScalar() || n.Scalar().empty() || n.Scalar()[0] == '-' ||
        !YAML::convert<std::uint64_t>::decode(n, v)) {
      fail(n, what + " must be a non-negative integer");
    }
    return v;
  }

  int integer(const YAML::Node& n, const std::string& what) const {
    int v = 0;
    if (!n.IsScalar() || !YAML::convert<int>::decode(n, v)) fail(n, what + " must be an integer");
    return v;
  }

  bool boolean(const YAML::Node& n, const std::string& what) const {
    if (!n.IsScalar() || (n.Scalar() != "true" && n.Scalar() != "false")) {
      fail(n, what + " must be true or false");
    }
    return n.Scalar() == "true";
  }

  std::map<std::string, std::string> strings(const YAML::Node& n, const std::string& what) const {
    if (!n.IsMap()) fail(n, what + " must be an object");
    std::map<std::string, std::string> out;
    for (const auto& kv : n) out[text(kv.first, what + " key")] = text(kv.second, what + " value");
    return out;
  }

  const std::string& name() const { return name_; }

 private:
  std::string name_;
};

// What every shard of a campaign shares.
struct Campaign {
  int runs = 0;
  std::uint64_t first_run = 0;
  double budget = 0.0;
  std::vector<std::string> scenes;
  std::vector<PlannerSpec> planners;
};

bool samePlanners(const std::vector<PlannerSpec>& a, const std::vector<PlannerSpec>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].label != b[i].label || a[i].planner != b[i].planner ||
        a[i].graph_planner != b[i].graph_planner || a[i].parameters != b[i].parameters ||
        a[i].settings != b[i].settings) {
      return false;
    }
  }
  return true;
}

// The first difference between two campaigns, "" if none.
std::string difference(const Campaign& a, const Campaign& b) {
  if (a.runs != b.runs) return "runs " + std::to_string(b.runs) + " vs " + std::to_string(a.runs);
  if (a.first_run != b.first_run) return "another first run";
  if (a.budget != b.budget) return "another budget";
  if (a.scenes != b.scenes) return "other scenes";
  if (!samePlanners(a.planners, b.planners)) return "other planners or planner parameters";
  return "";
}

}  // namespace

ShardSpec parseShard(const std::string& text, const std::string& option) {
  const auto slash = text.find('/');
  const auto digits = [](const std::string& s) {
    return !s.empty() && s.size() <= 7 &&
           std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  const std::string k = slash == std::string::npos ? "" : text.substr(0, slash);
  const std::string n = slash == std::string::npos ? "" : text.substr(slash + 1);
  if (!digits(k) || !digits(n)) {
    throw BenchError(option + " must be K/N (shard K of N, counted from 0), got '" + text + "'");
  }
  ShardSpec s;
  s.index = std::stoul(k);
  s.count = std::stoul(n);
  if (s.count < 1 || s.count > kMaxShards || s.index >= s.count) {
    throw BenchError(option + " K/N needs 0 <= K < N <= " + std::to_string(kMaxShards) + ", got '" +
                     text + "'");
  }
  return s;
}

std::string toShardJson(const BenchResult& result) {
  util::JsonWriter j(util::JsonWriter::Style::Spaced);
  j.beginObject();
  j.key(kFormatKey).value(kFormatVersion);
  j.lineBreak(1).key("shard").beginArray().value(result.shard_index).value(result.shard_count);
  j.endArray();
  j.lineBreak(1).key("runs").value(result.runs);
  j.key("first_run").value(static_cast<std::int64_t>(result.first_run));
  j.key("budget").value(result.budget);
  j.key("threads").value(static_cast<int>(result.threads));
  j.key("wall_seconds").value(result.wall_seconds);
  j.key("started").value(result.started);
  j.lineBreak(1).key("scenes").beginArray();
  for (const auto& s : result.scenes) j.value(s);
  j.endArray();
  j.lineBreak(1).key("planners").beginArray();
  for (const auto& p : result.planners) {
    j.lineBreak(2).beginObject();
    j.key("label").value(p.label);
    j.key("planner").value(p.planner);
    j.key("graph_planner").value(p.graph_planner);
    j.key("parameters");
    stringMap(j, p.parameters);
    j.key("settings");
    stringMap(j, p.settings);
    j.endObject();
  }
  j.lineBreak(1).endArray();
  j.lineBreak(1).key("episodes").beginArray();
  for (std::size_t i = 0; i < result.episodes.size(); ++i) {
    const EpisodeOutcome& e = result.episodes[i];
    if (e.scene.empty()) continue;  // not in this shard
    j.lineBreak(2).beginObject();
    j.key("index").value(i);
    j.key("scene").value(e.scene);
    j.key("planner").value(e.planner);
    j.key("run").value(static_cast<std::int64_t>(e.run));
    j.key("wall_seconds").value(e.wall_seconds);
    j.key("metrics").beginObject();
    for (const auto& f : kBoolFields) j.key(f.key).value(e.metrics.*f.member);
    for (const auto& f : kIntFields) j.key(f.key).value(e.metrics.*f.member);
    for (const auto& f : kDoubleFields) number(j.key(f.key), e.metrics.*f.member);
    j.key("step_times_ms").beginArray();
    for (const double t : e.metrics.step_times_ms) number(j, t);
    j.endArray();
    j.endObject();
    j.endObject();
  }
  j.lineBreak(1).endArray();
  // The limits this shard computed (index scene * runs + run), and the scenes every shard
  // skipped alike (the skip is decided before any work is split).
  j.lineBreak(1).key("limit_count").value(result.limits.size());
  j.lineBreak(1).key("limits").beginArray();
  for (std::size_t i = 0; i < result.limits.size(); ++i) {
    const LimitOutcome& l = result.limits[i];
    if (!l.computed) continue;  // not in this shard
    j.lineBreak(2).beginObject();
    j.key("index").value(i);
    j.key("feasible").value(l.feasible);
    j.key("proven_infeasible").value(l.proven_infeasible);
    j.key("searches").value(l.searches);
    number(j.key("time_to_goal"), l.time_to_goal);
    number(j.key("wall_ms"), l.wall_ms);
    number(j.key("resolution"), l.resolution);
    j.key("layer_stride").value(l.layer_stride);
    j.key("distance_queries").value(l.distance_queries);
    j.endObject();
  }
  j.lineBreak(1).endArray();
  j.lineBreak(1).key("skipped").beginArray();
  for (const auto& k : result.skipped) {
    j.beginObject().key("scene").value(k.scene).key("reason").value(k.reason).endObject();
  }
  j.endArray();
  j.endObject();
  return j.str() + "\n";
}

BenchResult mergeShards(const std::vector<ShardText>& shards) {
  if (shards.empty()) throw BenchError("no shard files to merge");
  BenchResult result;
  std::optional<Campaign> campaign;
  std::vector<std::string> owner;        // per episode index: the file it came from, "" if none yet
  std::vector<std::string> limit_owner;  // the same per limit index
  for (const auto& shard : shards) {
    const Reader r(shard.name);
    YAML::Node root;
    try {
      root = YAML::Load(shard.text);
    } catch (const YAML::Exception& e) {
      throw BenchError(shard.name + ":" + std::to_string(e.mark.line + 1) + ": not JSON: " + e.msg);
    }
    if (!root.IsMap() || !root[kFormatKey]) {
      throw BenchError(shard.name +
                       ": not a shard file (posh bench --shard K/N --json FILE writes one; the "
                       "tables' JSON of an unsharded run cannot be merged)");
    }
    if (r.integer(root[kFormatKey], kFormatKey) != kFormatVersion) {
      r.fail(root[kFormatKey], "shard file format " + root[kFormatKey].Scalar() +
                                   " is not the one this posh reads (" +
                                   std::to_string(kFormatVersion) + ")");
    }
    Campaign c;
    c.runs = r.integer(r.field(root, "runs", "the file"), "runs");
    if (c.runs < 1) r.fail(root["runs"], "runs must be >= 1");
    c.first_run = r.count(r.field(root, "first_run", "the file"), "first_run");
    c.budget = r.real(r.field(root, "budget", "the file"), "budget");
    const YAML::Node scenes = r.field(root, "scenes", "the file");
    if (!scenes.IsSequence() || scenes.size() == 0) r.fail(scenes, "scenes must be a list");
    for (const auto& s : scenes) c.scenes.push_back(r.text(s, "a scene name"));
    const YAML::Node planners = r.field(root, "planners", "the file");
    if (!planners.IsSequence() || planners.size() == 0) r.fail(planners, "planners must be a list");
    for (const auto& p : planners) {
      PlannerSpec spec;
      spec.label = r.text(r.field(p, "label", "a planner"), "label");
      spec.planner = r.text(r.field(p, "planner", "a planner"), "planner");
      spec.graph_planner = r.boolean(r.field(p, "graph_planner", "a planner"), "graph_planner");
      spec.parameters = r.strings(r.field(p, "parameters", "a planner"), "parameters");
      spec.settings = r.strings(r.field(p, "settings", "a planner"), "settings");
      c.planners.push_back(std::move(spec));
    }
    const std::size_t total =
        c.scenes.size() * c.planners.size() * static_cast<std::size_t>(c.runs);
    if (!campaign) {
      campaign = c;
      result.runs = c.runs;
      result.first_run = c.first_run;
      result.budget = c.budget;
      result.scenes = c.scenes;
      result.scene_data.assign(c.scenes.size(), nullptr);
      result.planners = c.planners;
      result.episodes.resize(total);
      owner.assign(total, "");
      const std::uint64_t limits = r.count(r.field(root, "limit_count", "the file"), "limit_count");
      if (limits != 0 && limits != c.scenes.size() * static_cast<std::size_t>(c.runs)) {
        r.fail(root["limit_count"], "limit_count must be 0 or scenes x runs");
      }
      result.limits.resize(limits);
      limit_owner.assign(limits, "");
      const YAML::Node skipped = r.field(root, "skipped", "the file");
      if (!skipped.IsSequence()) r.fail(skipped, "skipped must be a list");
      for (const auto& k : skipped) {
        result.skipped.push_back({r.text(r.field(k, "scene", "a skipped scene"), "scene"),
                                  r.text(r.field(k, "reason", "a skipped scene"), "reason")});
      }
      result.started = r.text(r.field(root, "started", "the file"), "started");
    } else {
      const std::string d = difference(*campaign, c);
      if (!d.empty()) {
        throw BenchError(shard.name + ": another campaign than " + shards.front().name + " (" + d +
                         ")");
      }
      result.started =
          std::min(result.started, r.text(r.field(root, "started", "the file"), "started"));
    }
    const int threads = r.integer(r.field(root, "threads", "the file"), "threads");
    result.threads = std::max(result.threads, static_cast<unsigned>(std::max(threads, 1)));
    result.wall_seconds =
        std::max(result.wall_seconds, r.real(r.field(root, "wall_seconds", "the file"), "wall"));

    const YAML::Node episodes = r.field(root, "episodes", "the file");
    if (!episodes.IsSequence()) r.fail(episodes, "episodes must be a list");
    for (const auto& e : episodes) {
      const std::uint64_t index = r.count(r.field(e, "index", "an episode"), "index");
      if (index >= total)
        r.fail(e, "episode index " + std::to_string(index) + " >= " + std::to_string(total) +
                      " episodes of the campaign");
      EpisodeOutcome out;
      out.scene = r.text(r.field(e, "scene", "an episode"), "scene");
      out.planner = r.text(r.field(e, "planner", "an episode"), "planner");
      out.run = r.count(r.field(e, "run", "an episode"), "run");
      out.wall_seconds = r.real(r.field(e, "wall_seconds", "an episode"), "wall_seconds");
      // The index fixes scene, planner and run: a file that disagrees is corrupt.
      const std::size_t runs = static_cast<std::size_t>(c.runs);
      const std::size_t planner = (index / runs) % c.planners.size();
      const std::size_t scene = index / (runs * c.planners.size());
      if (out.scene != c.scenes[scene] || out.planner != c.planners[planner].label ||
          out.run != c.first_run + index % runs) {
        r.fail(e, "episode " + std::to_string(index) + " should be " + c.scenes[scene] + " " +
                      c.planners[planner].label + " run " +
                      std::to_string(c.first_run + index % runs));
      }
      const YAML::Node m = r.field(e, "metrics", "an episode");
      for (const auto& f : kBoolFields)
        out.metrics.*f.member = r.boolean(r.field(m, f.key, "metrics"), f.key);
      for (const auto& f : kIntFields)
        out.metrics.*f.member = r.integer(r.field(m, f.key, "metrics"), f.key);
      for (const auto& f : kDoubleFields)
        out.metrics.*f.member = r.real(r.field(m, f.key, "metrics"), f.key);
      const YAML::Node times = r.field(m, "step_times_ms", "metrics");
      if (!times.IsSequence()) r.fail(times, "step_times_ms must be a list");
      for (const auto& t : times) out.metrics.step_times_ms.push_back(r.real(t, "a step time"));
      if (!owner[index].empty()) {
        r.fail(e, "episode " + std::to_string(index) + " (" + out.scene + " " + out.planner +
                      " run " + std::to_string(out.run) + ") is also in " + owner[index]);
      }
      owner[index] = shard.name;
      result.episodes[index] = std::move(out);
    }
    if (r.count(r.field(root, "limit_count", "the file"), "limit_count") != result.limits.size()) {
      r.fail(root["limit_count"], "limit_count differs from " + shards.front().name + "'s");
    }
    const YAML::Node limits = r.field(root, "limits", "the file");
    if (!limits.IsSequence()) r.fail(limits, "limits must be a list");
    for (const auto& l : limits) {
      const std::uint64_t index = r.count(r.field(l, "index", "a limit"), "index");
      if (index >= result.limits.size()) {
        r.fail(l, "limit index " + std::to_string(index) +
                      " >= " + std::to_string(result.limits.size()) + " limits of the campaign");
      }
      if (!limit_owner[index].empty()) {
        r.fail(l, "limit " + std::to_string(index) + " is also in " + limit_owner[index]);
      }
      LimitOutcome out;
      out.computed = true;
      out.feasible = r.boolean(r.field(l, "feasible", "a limit"), "feasible");
      out.proven_infeasible =
          r.boolean(r.field(l, "proven_infeasible", "a limit"), "proven_infeasible");
      out.searches = r.integer(r.field(l, "searches", "a limit"), "searches");
      out.time_to_goal = r.real(r.field(l, "time_to_goal", "a limit"), "time_to_goal");
      out.wall_ms = r.real(r.field(l, "wall_ms", "a limit"), "wall_ms");
      out.resolution = r.real(r.field(l, "resolution", "a limit"), "resolution");
      out.layer_stride = r.integer(r.field(l, "layer_stride", "a limit"), "layer_stride");
      out.distance_queries = static_cast<std::int64_t>(
          r.count(r.field(l, "distance_queries", "a limit"), "distance_queries"));
      limit_owner[index] = shard.name;
      result.limits[index] = out;
    }
  }
  std::size_t missing = 0;
  std::string first_missing;
  for (std::size_t i = 0; i < owner.size(); ++i) {
    if (!owner[i].empty()) continue;
    if (missing++ == 0) first_missing = std::to_string(i);
  }
  if (missing > 0) {
    throw BenchError("the shards hold " + std::to_string(owner.size() - missing) + " of " +
                     std::to_string(owner.size()) + " episodes: " + std::to_string(missing) +
                     " missing, the first is episode " + first_missing +
                     " (is a shard file left out?)");
  }
  for (std::size_t i = 0; i < limit_owner.size(); ++i) {
    if (!limit_owner[i].empty()) continue;
    throw BenchError("the shards hold " +
                     std::to_string(std::count_if(limit_owner.begin(), limit_owner.end(),
                                                  [](const auto& o) { return !o.empty(); })) +
                     " of " + std::to_string(limit_owner.size()) +
                     " limits: the first missing is limit " + std::to_string(i) +
                     " (is a shard file left out?)");
  }
  return result;
}

}  // namespace posh::bench
