#pragma once
// Small helpers shared by the posh subcommands: option parsing and file output.

#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace posh::apps {

/// A problem with the command line; the command prints it with its usage and exits 2.
class UsageError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Parses a whole string as a finite number; throws UsageError naming the option.
double parseNumber(const std::string& option, const std::string& text);
/// Parses a whole string as a non-negative integer; throws UsageError naming the option.
std::uint64_t parseCount(const std::string& option, const std::string& text);
/// The value of the option args[i], advancing i to it. Throws UsageError "unknown option X" when
/// X is not one of `known` (checked first, so an unknown last argument is named as unknown) and
/// "option X needs a value" when X is the last argument.
const std::string& optionValue(const std::vector<std::string>& args, std::size_t& i,
                               std::initializer_list<const char*> known);
/// Splits "key=value"; throws UsageError if there is no '=' or the key is empty.
std::pair<std::string, std::string> parseAssignment(const std::string& option,
                                                    const std::string& text);

/// Writes text to a file; throws std::runtime_error if it cannot.
void writeFile(const std::string& path, const std::string& text);

}  // namespace posh::apps
