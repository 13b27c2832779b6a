#include "CliUtil.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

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

std::uint64_t parseCountIn(const std::string& option, const std::string& text, std::uint64_t lo,
                           std::uint64_t hi) {
  const std::uint64_t n = parseCount(option, text);
  if (n < lo || n > hi) {
    throw UsageError(option + " must be in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                     "]");
  }
  return n;
}

double parsePositive(const std::string& option, const std::string& text) {
  const double v = parseNumber(option, text);
  if (!(v > 0)) throw UsageError(option + " must be > 0");
  return v;
}

double parseSeconds(const std::string& option, const std::string& text) {
  const double v = parseNumber(option, text);
  if (!(v > 0) || v > kMaxTimeLimitSeconds) {
    std::ostringstream range;
    range << option << " must be in (0, " << kMaxTimeLimitSeconds << "] s, got " << text;
    throw UsageError(range.str());
  }
  return v;
}

void requireOutputFolder(const std::string& file) {
  if (file.empty()) return;
  const std::filesystem::path parent = std::filesystem::path(file).parent_path();
  std::error_code ec;
  if (!parent.empty() && !std::filesystem::is_directory(parent, ec)) {
    throw UsageError("no folder " + parent.string() + " for " + file);
  }
}

std::pair<std::string, std::string> parseAssignment(const std::string& option,
                                                    const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw UsageError(option + " expects key=value, got '" + text + "'");
  }
  return {text.substr(0, eq), text.substr(eq + 1)};
}

ArgParser& ArgParser::add(Option option) {
  for (const auto& o : options_) {
    if (o.name == option.name) throw std::logic_error("option " + option.name + " declared twice");
  }
  options_.push_back(std::move(option));
  return *this;
}

ArgParser& ArgParser::flag(const std::string& name, std::function<void()> on) {
  return add({name, 0, "", [on](const std::vector<std::string>&) { on(); }});
}

ArgParser& ArgParser::flag(const std::string& name, bool& target) {
  return flag(name, [&target] { target = true; });
}

ArgParser& ArgParser::option(const std::string& name, ValueHandler on) {
  return add({name, 1, "", [on](const std::vector<std::string>& v) { on(v[0]); }});
}

ArgParser& ArgParser::option(const std::string& name, std::string& target) {
  return option(name, [&target](const std::string& v) { target = v; });
}

ArgParser& ArgParser::option(const std::string& name, double& target) {
  return option(name, [&target, name](const std::string& v) { target = parseNumber(name, v); });
}

ArgParser& ArgParser::option(const std::string& name, std::uint64_t& target) {
  return option(name, [&target, name](const std::string& v) { target = parseCount(name, v); });
}

ArgParser& ArgParser::values(const std::string& name, int count, ValuesHandler on) {
  if (count < 1) throw std::logic_error("option " + name + " needs a positive value count");
  return add({name, count, "", std::move(on)});
}

ArgParser& ArgParser::list(const std::string& name, const std::string& what, ValueHandler on) {
  return add({name, -1, what, [on](const std::vector<std::string>& v) {
                for (const auto& item : v) on(item);
              }});
}

ArgParser& ArgParser::positional(ValueHandler on) {
  positional_ = std::move(on);
  return *this;
}

void ArgParser::parse(const std::vector<std::string>& args) const {
  const auto isOption = [](const std::string& a) { return a.rfind("--", 0) == 0; };
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (!isOption(a)) {
      if (!positional_) throw UsageError("unexpected argument '" + a + "'");
      positional_(a);
      continue;
    }
    const auto o = std::find_if(options_.begin(), options_.end(),
                                [&a](const Option& option) { return option.name == a; });
    if (o == options_.end()) throw UsageError("unknown option " + a);
    std::vector<std::string> values;
    if (o->count < 0) {
      while (i + 1 < args.size() && !isOption(args[i + 1])) values.push_back(args[++i]);
      if (values.empty()) throw UsageError(a + " needs at least one " + o->what);
    } else {
      const auto count = static_cast<std::size_t>(o->count);
      if (args.size() - 1 - i < count) {
        throw UsageError("option " + a + " needs " +
                         (count == 1 ? std::string("a value") : std::to_string(count) + " values"));
      }
      values.assign(args.begin() + static_cast<std::ptrdiff_t>(i) + 1,
                    args.begin() + static_cast<std::ptrdiff_t>(i + count) + 1);
      i += count;
    }
    o->on(values);
  }
}

void writeFile(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  if (!f || !(f << text)) throw std::runtime_error("cannot write " + path);
}

}  // namespace posh::apps
