#pragma once
// The one JSON writer behind every JSON file POSH writes (`posh run --json`, `posh plan --json`,
// `posh bench --json`): a streaming writer, so large trajectories are not built as a tree first.

#include <cstdint>
#include <string>
#include <vector>

namespace posh::util {

/// Streaming JSON writer: objects, arrays, strings, numbers, booleans and null.
///
/// Strings are escaped as RFC 8259 requires: `"` and `\` with a backslash, the control
/// characters U+0000..U+001F as \b \f \n \r \t or \u00XX; every other byte (UTF-8 included) is
/// copied unchanged. A double is written with 17 significant digits, enough to read back the
/// same double, or with the digits asked for; a non-finite double (NaN, +-inf) becomes null,
/// since JSON has no such numbers.
///
/// Layout: compact (`{"a":1,"b":[2,3]}`) or, with Style::Spaced, `{"a": 1, "b": [2, 3]}`.
/// lineBreak(n) puts a new line and n spaces before the next element or closing bracket (in
/// place of the space after a comma), for files meant to be read one record per line.
/// The writer does not check that keys and values alternate; the caller writes well-formed JSON.
class JsonWriter {
 public:
  enum class Style { Compact, Spaced };
  explicit JsonWriter(Style style = Style::Compact) : style_(style) {}

  JsonWriter& beginObject();
  JsonWriter& endObject();
  JsonWriter& beginArray();
  JsonWriter& endArray();
  JsonWriter& key(const std::string& k);
  JsonWriter& value(double v);  ///< 17 significant digits; non-finite numbers become null
  /// `significant_digits` (1..17) significant digits, as printf's %.Ng; non-finite become null.
  JsonWriter& value(double v, int significant_digits);
  JsonWriter& value(std::int64_t v);
  JsonWriter& value(int v) { return value(static_cast<std::int64_t>(v)); }
  JsonWriter& value(std::size_t v) { return value(static_cast<std::int64_t>(v)); }
  JsonWriter& value(bool v);
  JsonWriter& value(const std::string& v);
  JsonWriter& value(const char* v) { return value(std::string(v)); }
  JsonWriter& null();
  /// A new line and `indent` spaces before whatever is written next (element or bracket).
  JsonWriter& lineBreak(int indent);

  const std::string& str() const { return out_; }

 private:
  JsonWriter& open(char bracket);
  JsonWriter& close(char bracket);
  void separator();
  void pendingBreak();
  Style style_;
  std::string out_;
  std::vector<bool> first_;  // per open container: no element written yet
  bool after_key_ = false;
  int break_indent_ = -1;  // < 0: no line break pending
};

/// `s` as a quoted, escaped JSON string (the escaping JsonWriter uses).
std::string jsonString(const std::string& s);

}  // namespace posh::util
