#pragma once
// Small helpers shared by the posh subcommands: option parsing and JSON output.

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

/// Minimal streaming JSON writer (objects, arrays, numbers, strings, booleans).
class JsonWriter {
 public:
  JsonWriter& beginObject();
  JsonWriter& endObject();
  JsonWriter& beginArray();
  JsonWriter& endArray();
  JsonWriter& key(const std::string& k);
  JsonWriter& value(double v);  ///< non-finite numbers become null
  JsonWriter& value(std::int64_t v);
  JsonWriter& value(int v) { return value(static_cast<std::int64_t>(v)); }
  JsonWriter& value(std::size_t v) { return value(static_cast<std::int64_t>(v)); }
  JsonWriter& value(bool v);
  JsonWriter& value(const std::string& v);
  JsonWriter& value(const char* v) { return value(std::string(v)); }
  std::string str() const { return out_.str(); }

 private:
  void separator();
  std::ostringstream out_;
  std::vector<bool> first_;  // per open container: no element written yet
  bool after_key_ = false;
};

/// Writes text to a file; throws std::runtime_error if it cannot.
void writeFile(const std::string& path, const std::string& text);

}  // namespace posh::apps
