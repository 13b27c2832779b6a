#pragma once
/// @file
/// The benchmark's planner settings file (config/bench.yaml, docs/design.md §9): parameter values
/// per planner, values shared by every graph planner, and named variants of a planner (for tables
/// such as the paper's Table III, N_I = 2 / 4 / 6). The file is read here; the parameter names
/// are checked against the planners when a benchmark starts (posh::bench::resolvePlanners), and
/// every error names the file and line.
///
///   shared:                       # applied to every graph planner (POSH, GPMP2, GPMPGraph)
///     safety_distance: 0.5
///   POSH: {chains: 4, interconnect_ratio: 0.5}
///   POSH_N2: {planner: POSH, chains: 2}   # a variant: --planners POSH_N2

#include <map>
#include <stdexcept>
#include <string>

namespace posh::bench {

/// Invalid benchmark input: unknown planner, unknown parameter, bad settings file. what() is
/// "file:line: message" when the problem is in a file.
class BenchError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// One key: value of the settings file.
struct Setting {
  std::string value;
  int line = 0;  ///< 1-based line in the file (0 if not from a file)
};

using Settings = std::map<std::string, Setting>;

/// A planner entry of the file: a registered planner's own settings (planner == its key) or a
/// variant (planner = the base planner, given by the entry's `planner:` key).
struct PlannerSection {
  std::string planner;   ///< registered planner name (planners::plannerNames())
  bool variant = false;  ///< the entry has a `planner:` key
  int line = 0;
  Settings parameters;
};

struct BenchConfig {
  std::string file;  ///< for error messages; empty if built in code
  Settings shared;   ///< applied to every graph planner, before its own section
  std::map<std::string, PlannerSection> sections;  ///< by entry name (planner or variant)
};

/// Parses settings text. Checks the structure (mappings of scalars, a known base planner for
/// each entry; an entry that is neither a registered planner nor a variant is an error listing
/// the valid planners). @throws BenchError "file:line: message".
BenchConfig parseBenchConfig(const std::string& yaml_text, const std::string& file = "<string>");

/// Reads and parses a settings file. @throws BenchError (also when it cannot be read).
BenchConfig loadBenchConfig(const std::string& path);

}  // namespace posh::bench
