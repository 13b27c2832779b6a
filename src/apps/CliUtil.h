#pragma once
// Small helpers shared by the posh subcommands: option parsing and file output.

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace posh::apps {

/// A problem with the command line; the command prints it with its usage and exits 2.
class UsageError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Thrown by a --help handler to stop parsing; the command prints its usage and exits 0.
struct HelpRequested {};

/// Parses a whole string as a finite number; throws UsageError naming the option.
double parseNumber(const std::string& option, const std::string& text);
/// Parses a whole string as a non-negative integer; throws UsageError naming the option.
std::uint64_t parseCount(const std::string& option, const std::string& text);
/// parseCount within [lo, hi]; throws UsageError "X must be in [lo, hi]".
std::uint64_t parseCountIn(const std::string& option, const std::string& text, std::uint64_t lo,
                           std::uint64_t hi);
/// parseNumber, > 0; throws UsageError "X must be > 0".
double parsePositive(const std::string& option, const std::string& text);
/// Longest planning time a command accepts [s]: one day. OMPL turns a time limit into a clock
/// time point, which overflows (and has then already passed) near 9e9 s.
constexpr double kMaxTimeLimitSeconds = 86400.0;
/// A planning time limit or budget in (0, kMaxTimeLimitSeconds] s; throws UsageError naming the
/// option and the range.
double parseSeconds(const std::string& option, const std::string& text);
/// An output FILE is written after the work that fills it (a plan, an episode, a benchmark):
/// throws UsageError "no folder DIR for FILE" up front when FILE's folder does not exist, so a
/// typo does not cost the whole run. An empty FILE (output not asked for) passes.
void requireOutputFolder(const std::string& file);
/// Splits "key=value"; throws UsageError if there is no '=' or the key is empty.
std::pair<std::string, std::string> parseAssignment(const std::string& option,
                                                    const std::string& text);

/// The one command-line parser of the subcommands, declared option by option:
///
///   std::string json;
///   ArgParser()
///       .flag("--verbose", verbose)
///       .option("--json", json)
///       .option("--set", [&](const std::string& v) { sets.push_back(parseAssignment("--set", v));
///       }) .values("--start", 2, [&](const std::vector<std::string>& xy) { ... })
///       .list("--scenes", "FILE", [&](const std::string& file) { ... })
///       .positional([&](const std::string& a) { ... })
///       .parse(args);
///
/// An argument starting with "--" is an option; every other argument is positional. Handlers
/// run in command-line order, so an option given twice runs its handler twice (repeated --set
/// collects; a repeated --json keeps the last). A value is the next argument whatever it looks
/// like (`--json --verbose` writes to a file named --verbose). Errors, as UsageError:
///   "unknown option X"                 X is not declared (checked first, also for a last X)
///   "option X needs a value"           X is declared with one value and is the last argument
///   "option X needs N values"          fewer than N arguments follow X
///   "X needs at least one WHAT"        a list option followed by no value
///   "unexpected argument 'A'"          A positional argument and no positional handler
/// and whatever a handler throws.
class ArgParser {
 public:
  using ValueHandler = std::function<void(const std::string&)>;
  using ValuesHandler = std::function<void(const std::vector<std::string>&)>;

  ArgParser& flag(const std::string& name, std::function<void()> on);
  ArgParser& flag(const std::string& name, bool& target);
  /// One value, given to `on` each time the option appears.
  ArgParser& option(const std::string& name, ValueHandler on);
  ArgParser& option(const std::string& name, std::string& target);
  /// parseNumber: a finite number.
  ArgParser& option(const std::string& name, double& target);
  /// parseCount: a non-negative integer.
  ArgParser& option(const std::string& name, std::uint64_t& target);
  /// Exactly `count` values (--start X Y).
  ArgParser& values(const std::string& name, int count, ValuesHandler on);
  /// One or more values, up to the next argument starting with "--" (--scenes FILE...);
  /// `what` names a value in the error for none.
  ArgParser& list(const std::string& name, const std::string& what, ValueHandler on);
  ArgParser& positional(ValueHandler on);

  void parse(const std::vector<std::string>& args) const;

 private:
  struct Option {
    std::string name;
    int count = 0;  // values; 0: a flag; -1: a list of one or more
    std::string what;
    ValuesHandler on;
  };
  ArgParser& add(Option option);
  std::vector<Option> options_;
  ValueHandler positional_;
};

/// Writes text to a file; throws std::runtime_error if it cannot.
void writeFile(const std::string& path, const std::string& text);

}  // namespace posh::apps
