#include "posh/util/JsonWriter.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace posh::util {

namespace {

void appendEscaped(std::string& out, const std::string& s) {
  out += '"';
  for (const char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\b':
        out += "\\b";
        break;
      case '\f':
        out += "\\f";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buffer[8];
          std::snprintf(buffer, sizeof buffer, "\\u%04x", static_cast<unsigned>(c));
          out += buffer;
        } else {
          out += c;  // printable ASCII and UTF-8 bytes pass through
        }
    }
  }
  out += '"';
}

}  // namespace

std::string jsonString(const std::string& s) {
  std::string out;
  appendEscaped(out, s);
  return out;
}

void JsonWriter::pendingBreak() {
  if (break_indent_ < 0) return;
  out_ += '\n';
  out_.append(static_cast<std::size_t>(break_indent_), ' ');
  break_indent_ = -1;
}

void JsonWriter::separator() {
  if (after_key_) {
    after_key_ = false;
    pendingBreak();
    return;
  }
  if (!first_.empty()) {
    if (!first_.back()) {
      out_ += ',';
      if (break_indent_ < 0 && style_ == Style::Spaced) out_ += ' ';
    }
    first_.back() = false;
  }
  pendingBreak();
}

JsonWriter& JsonWriter::open(char bracket) {
  separator();
  out_ += bracket;
  first_.push_back(true);
  return *this;
}

JsonWriter& JsonWriter::close(char bracket) {
  pendingBreak();
  out_ += bracket;
  first_.pop_back();
  return *this;
}

JsonWriter& JsonWriter::beginObject() {
  return open('{');
}
JsonWriter& JsonWriter::endObject() {
  return close('}');
}
JsonWriter& JsonWriter::beginArray() {
  return open('[');
}
JsonWriter& JsonWriter::endArray() {
  return close(']');
}

JsonWriter& JsonWriter::key(const std::string& k) {
  separator();
  appendEscaped(out_, k);
  out_ += style_ == Style::Spaced ? ": " : ":";
  after_key_ = true;
  return *this;
}

JsonWriter& JsonWriter::value(double v) {
  return value(v, 17);
}

JsonWriter& JsonWriter::value(double v, int significant_digits) {
  if (significant_digits < 1 || significant_digits > 17) {
    throw std::invalid_argument("JsonWriter: significant digits must be in [1, 17]");
  }
  separator();
  if (std::isfinite(v)) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.*g", significant_digits, v);
    out_ += buffer;
  } else {
    out_ += "null";
  }
  return *this;
}

JsonWriter& JsonWriter::value(std::int64_t v) {
  separator();
  out_ += std::to_string(v);
  return *this;
}

JsonWriter& JsonWriter::value(bool v) {
  separator();
  out_ += v ? "true" : "false";
  return *this;
}

JsonWriter& JsonWriter::value(const std::string& v) {
  separator();
  appendEscaped(out_, v);
  return *this;
}

JsonWriter& JsonWriter::null() {
  separator();
  out_ += "null";
  return *this;
}

JsonWriter& JsonWriter::lineBreak(int indent) {
  break_indent_ = indent < 0 ? 0 : indent;
  return *this;
}

}  // namespace posh::util
