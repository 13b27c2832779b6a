#include "posh/bench/BenchConfig.h"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "PlannerParams.h"
#include "posh/planners/PlannerRegistry.h"

namespace posh::bench {

namespace {

constexpr std::size_t kMaxFileBytes = 1 << 20;

int lineOf(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return mark.line >= 0 ? mark.line + 1 : 0;
}

[[noreturn]] void fail(const std::string& file, int line, const std::string& message) {
  throw BenchError(file + ":" + std::to_string(line) + ": " + message);
}

std::string scalar(const std::string& file, const YAML::Node& node, const std::string& what) {
  if (!node.IsScalar()) fail(file, lineOf(node), what + " must be a single value");
  return node.Scalar();
}

// YAML booleans as OMPL's bool parameters spell them.
std::string normalised(const std::string& value) {
  std::string lower = value;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (lower == "true") return "1";
  if (lower == "false") return "0";
  return value;
}

// Reads a mapping of parameter: value, checking each against the planner `planner` (or,
// for `shared`, against every graph planner) with a probe instance.
Settings readSettings(const std::string& file, const YAML::Node& node, const std::string& where,
                      const std::vector<std::string>& check_planners, bool skip_planner_key) {
  Settings out;
  if (node.IsNull()) return out;
  if (!node.IsMap()) fail(file, lineOf(node), where + " must be a mapping of parameter: value");
  for (auto it = node.begin(); it != node.end(); ++it) {
    const std::string key = scalar(file, it->first, "a parameter name");
    const int line = lineOf(it->first);
    if (skip_planner_key && key == "planner") continue;
    if (out.count(key)) fail(file, line, where + ": duplicate parameter '" + key + "'");
    const std::string value = normalised(scalar(file, it->second, where + "." + key));
    for (const auto& planner : check_planners) {
      const auto probe = detail::probePlanner(planner);
      try {
        planners::applyParameters(*probe, {{key, value}});
      } catch (const std::invalid_argument& e) {
        fail(file, line, where + ": " + e.what());
      }
    }
    out[key] = Setting{value, line};
  }
  return out;
}

std::vector<std::string> graphPlanners() {
  std::vector<std::string> out;
  for (const auto& name : planners::plannerNames()) {
    if (detail::isGraphPlanner(name)) out.push_back(name);
  }
  return out;
}

}  // namespace

BenchConfig parseBenchConfig(const std::string& yaml_text, const std::string& file) {
  BenchConfig config;
  config.file = file;
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    fail(file, e.mark.line >= 0 ? e.mark.line + 1 : 0, e.msg);
  }
  if (!root.IsDefined() || root.IsNull()) return config;
  if (!root.IsMap()) {
    fail(file, lineOf(root), "expected a mapping of shared / planner / variant entries");
  }
  std::set<std::string> seen;
  for (auto it = root.begin(); it != root.end(); ++it) {
    const std::string name = scalar(file, it->first, "an entry name");
    const int line = lineOf(it->first);
    if (!seen.insert(name).second) fail(file, line, "duplicate entry '" + name + "'");
    const YAML::Node body = it->second;
    if (name == "shared") {
      config.shared = readSettings(file, body, "shared", graphPlanners(), false);
      continue;
    }
    PlannerSection section;
    section.line = line;
    if (body.IsMap() && body["planner"]) {
      section.variant = true;
      section.planner = scalar(file, body["planner"], name + ".planner");
      if (!detail::isRegisteredPlanner(section.planner)) {
        fail(file, lineOf(body["planner"]),
             name + ".planner: unknown planner '" + section.planner +
                 "'; valid planners: " + detail::join(planners::plannerNames()));
      }
      if (detail::isRegisteredPlanner(name)) {
        fail(file, line, "variant '" + name + "' has the name of a planner; rename it");
      }
    } else {
      if (!detail::isRegisteredPlanner(name)) {
        fail(file, line,
             "unknown planner '" + name +
                 "'; valid planners: " + detail::join(planners::plannerNames()) +
                 " (a variant needs 'planner: NAME'; 'shared' applies to all graph planners)");
      }
      section.planner = name;
    }
    section.parameters = readSettings(file, body, name, {section.planner}, section.variant);
    config.sections[name] = std::move(section);
  }
  return config;
}

BenchConfig loadBenchConfig(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw BenchError(path + ":0: cannot read the file");
  std::ostringstream text;
  char buffer[8192];
  std::size_t total = 0;
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    total += static_cast<std::size_t>(in.gcount());
    if (total > kMaxFileBytes) throw BenchError(path + ":0: file larger than 1 MiB");
    text.write(buffer, in.gcount());
  }
  return parseBenchConfig(text.str(), path);
}

}  // namespace posh::bench
