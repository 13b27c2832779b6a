#include "CliUtil.h"

#include <fstream>
#include <iomanip>
#include <limits>

namespace posh::apps {

double parseNumber(const std::string& option, const std::string& text) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (text.empty() || used != text.size() || !std::isfinite(v)) {
    throw UsageError(option + " expects a number, got '" + text + "'");
  }
  return v;
}

std::uint64_t parseCount(const std::string& option, const std::string& text) {
  if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos ||
      text.size() > 18) {
    throw UsageError(option + " expects a non-negative integer, got '" + text + "'");
  }
  return std::stoull(text);
}

const std::string& optionValue(const std::vector<std::string>& args, std::size_t& i,
                               std::initializer_list<const char*> known) {
  const std::string& option = args.at(i);
  bool found = false;
  for (const char* k : known) found = found || option == k;
  if (!found) throw UsageError("unknown option " + option);
  if (i + 1 >= args.size()) throw UsageError("option " + option + " needs a value");
  return args[++i];
}

std::pair<std::string, std::string> parseAssignment(const std::string& option,
                                                    const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw UsageError(option + " expects key=value, got '" + text + "'");
  }
  return {text.substr(0, eq), text.substr(eq + 1)};
}

void writeFile(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  if (!f || !(f << text)) throw std::runtime_error("cannot write " + path);
}

}  // namespace posh::apps
