#include "posh/scene/SceneLoader.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <new>
#include <sstream>
#include <system_error>
#include <utility>
#include <vector>

#include "LoaderRules.h"
#include "MapLoader.h"
#include "posh/scene/SceneLimits.h"

namespace posh::scene {

namespace {

// Messages quote user input, which may be binary: escape anything but printable ASCII so that a
// terminal or log shows it safely.
std::string printable(const std::string& text) {
  static const char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u < 0x7f) {
      out += c;
    } else {
      out += "\\x";
      out += kHex[u >> 4];
      out += kHex[u & 15];
    }
  }
  return out;
}

// Most characters of a message after escaping: the places that quote user input clip it to
// loader::kMaxQuoted already; this bounds what any message can grow to.
constexpr std::size_t kMaxMessage = 1000;

std::string composeWhat(const std::string& file, int line, const std::string& field,
                        const std::string& message) {
  std::string out = file;
  if (line > 0) out += ":" + std::to_string(line);
  out += ": ";
  if (!field.empty()) out += loader::clip(printable(field)) + ": ";
  return out + loader::clip(printable(message), kMaxMessage);
}

}  // namespace

SceneError::SceneError(std::string file, int line, std::string field, const std::string& message)
    : std::runtime_error(composeWhat(file, line, field, message)),
      file_(std::move(file)),
      line_(line),
      field_(loader::clip(field)) {}

namespace {

using loader::clip;
using loader::formatNumber;

using limits::kMaxSceneFileBytes;
using limits::kMaxSceneNesting;

// ---- pre-scan ----------------------------------------------------------------------------------
// yaml-cpp parses recursively, one stack frame chain per nesting level. 0.7 has its own depth
// guard, but we bound nesting far below it so that the loader is safe whatever stack it runs on.
// The scan is conservative: every '[' / '{' counts, and a closing bracket is only credited outside
// what looks like a quoted scalar or a comment, so misreading quotes can only over-estimate depth
// (a spurious error on a pathological file), never under-estimate it.
void prescan(const std::string& text, const std::string& file) {
  if (text.size() > kMaxSceneFileBytes) {
    throw SceneError(file, 0, "",
                     "file too large (" + std::to_string(text.size()) + " bytes, limit " +
                         std::to_string(kMaxSceneFileBytes >> 20) + " MiB)");
  }
  int line = 1;
  int flow = 0;
  char quote = 0;  // '\'' or '"' while inside a quoted scalar
  bool comment = false;
  bool line_start = true;
  int column = 0;
  std::vector<int> indents;  // columns of the open block levels
  int dashes = 0;            // "- " indicators seen at the start of the current line
  char prev = '\n';
  // Documents: a "---" line starts one, content before any "---" starts the first one, "..."
  // ends one. The loader reads one document; a second is an error.
  int documents = 0;
  bool ended = false;  // a "..." closed the current document
  const auto startDocument = [&](bool marker) {
    if (documents > 0 && (marker || ended)) {
      throw SceneError(file, line, "", "expected a single YAML document");
    }
    if (documents == 0) documents = 1;
  };
  // A UTF-8 byte order mark is not content.
  const std::size_t begin = text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
  for (std::size_t i = begin; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      comment = false;
      line_start = true;
      column = 0;
      dashes = 0;
      prev = c;
      continue;
    }
    if (c == '[' || c == '{') {
      if (++flow > kMaxSceneNesting) {
        throw SceneError(file, line, "",
                         "nesting deeper than " + std::to_string(kMaxSceneNesting) + " levels");
      }
    }
    if (quote) {
      if (quote == '"' && c == '\\') {
        ++i;  // the escaped character cannot end the scalar (a '\n' there is still a new line)
        if (i < text.size() && text[i] == '\n') {
          ++line;
          column = 0;
        }
        prev = 0;
        continue;
      }
      if (c == quote) {
        if (quote == '\'' && i + 1 < text.size() && text[i + 1] == '\'') {
          ++i;  // '' is an escaped quote inside a single-quoted scalar
        } else {
          quote = 0;
        }
      }
      prev = c;
      continue;
    }
    if (comment) continue;
    if (line_start) {
      if (c == ' ') {
        ++column;
        prev = c;
        continue;
      }
      if (c == '#' || c == '\r') {
        line_start = false;
        comment = c == '#';
        continue;
      }
      line_start = false;
      if (column == 0 && (c == '-' || c == '.') && text.compare(i, 3, std::string(3, c)) == 0 &&
          (i + 3 == text.size() || text[i + 3] == ' ' || text[i + 3] == '\t' ||
           text[i + 3] == '\n' || text[i + 3] == '\r')) {
        if (c == '-') {
          startDocument(true);
        } else {
          ended = documents > 0;
        }
        i += 2;
        prev = c;
        continue;
      }
      if (column == 0 && c == '%') {  // a directive line (%YAML, %TAG)
        comment = true;
        continue;
      }
      startDocument(false);
      // First character of a content line at block level: track indentation levels.
      if (flow == 0) {
        while (!indents.empty() && indents.back() > column) indents.pop_back();
        if (indents.empty() || indents.back() < column) indents.push_back(column);
      }
    }
    // Compact block sequences ("- - - x") nest without indentation.
    if ((c == '-' || c == '?') && (prev == ' ' || prev == '\n' || prev == '\t') &&
        (i + 1 >= text.size() || text[i + 1] == ' ' || text[i + 1] == '\n')) {
      ++dashes;
    }
    if (static_cast<int>(indents.size()) + dashes > kMaxSceneNesting) {
      throw SceneError(
          file, line, "",
          "indentation nested deeper than " + std::to_string(kMaxSceneNesting) + " levels");
    }
    if (c == '#' && (prev == ' ' || prev == '\t' || prev == '\n' || prev == ',' || prev == '[' ||
                     prev == '{' || prev == ']' || prev == '}' || prev == '"' || prev == '\'')) {
      comment = true;
      continue;
    }
    if ((c == '"' || c == '\'') &&
        (prev == ' ' || prev == '\t' || prev == '\n' || prev == '[' || prev == '{' || prev == ',' ||
         prev == ':' || prev == '-' || prev == '?' || prev == '"' || prev == '\'' || prev == ']' ||
         prev == '}' || prev == '!' || prev == '&' || prev == '*' || prev == '|' || prev == '>')) {
      quote = c;
      prev = c;
      continue;
    }
    // Anchors and aliases: yaml-cpp shares an aliased node, but everything that reads it (the
    // checks, the error messages, the Scene) copies it once per alias: 1000 aliases to a 3 MiB
    // scalar made a 3 MB file cost 3 GB and a minute. A scene has no use for them. An indicator
    // starts a node, so it follows a separator; no scene word may contain '&' or '*' anyway.
    if ((c == '&' || c == '*') &&
        (prev == ' ' || prev == '\t' || prev == '\n' || prev == '[' || prev == '{' ||
         prev == ',') &&
        i + 1 < text.size() && text[i + 1] != ' ' && text[i + 1] != '\n' && text[i + 1] != '\t' &&
        text[i + 1] != '\r' && text[i + 1] != ',' && text[i + 1] != ']' && text[i + 1] != '}') {
      throw SceneError(file, line, "",
                       c == '&' ? "YAML anchors (&name) are not supported in scene files; write "
                                  "the value out"
                                : "YAML aliases (*name) are not supported in scene files; write "
                                  "the value out");
    }
    if ((c == ']' || c == '}') && flow > 0) --flow;
    prev = c;
  }
  if (documents == 0) throw SceneError(file, 0, "", "empty file: expected a map of scene keys");
}

// ---- strict YAML reading
// -------------------------------------------------------------------------

int lineOf(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return mark.line >= 0 ? mark.line + 1 : 0;
}

std::string describeNode(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "nothing (null)";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a map";
    case YAML::NodeType::Scalar: {
      std::string text = node.Scalar();
      if (text.size() > 40) text = text.substr(0, 40) + "...";
      return "'" + text + "'";
    }
    case YAML::NodeType::Undefined:
      break;
  }
  return "nothing";
}

std::string join(const std::vector<std::string>& words) {
  std::string out;
  for (const auto& w : words) out += (out.empty() ? "" : ", ") + w;
  return out;
}

struct Entry {
  std::string key;
  int line = 0;  // line of the key
  YAML::Node value;
};

// A map whose keys have been checked against an allowed list.
struct MapView {
  std::string path;  // dotted path of the map itself ("" at top level)
  int line = 0;      // line of the key that holds the map (or of the map itself)
  std::vector<Entry> entries;

  const Entry* find(const std::string& key) const {
    for (const auto& e : entries) {
      if (e.key == key) return &e;
    }
    return nullptr;
  }
  std::string field(const std::string& key) const { return path.empty() ? key : path + "." + key; }
};

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  const std::string& file() const { return file_; }

  [[noreturn]] void fail(int line, const std::string& field, const std::string& message) const {
    throw SceneError(file_, line, field, message);
  }

  // Line of a field for the semantic checks: the closest recorded ancestor.
  int lineFor(std::string field) const {
    for (;;) {
      const auto it = lines_.find(field);
      if (it != lines_.end()) return it->second;
      const std::size_t cut = field.find_last_of(".[");
      if (cut == std::string::npos || cut == 0) return 0;
      field.resize(cut);
    }
  }

  using Hint = std::string (*)(const std::string& key);

  MapView map(const YAML::Node& node, const std::string& path, int line,
              const std::vector<std::string>& allowed, Hint hint = nullptr) {
    if (!node.IsMap()) {
      fail(line ? line : lineOf(node), path, "expected a map, got " + describeNode(node));
    }
    MapView view{path, line ? line : lineOf(node), {}};
    for (auto it = node.begin(); it != node.end(); ++it) {
      const YAML::Node key = it->first;
      const int key_line = lineOf(key);
      if (!key.IsScalar())
        fail(key_line, path, "keys must be plain words, got " + describeNode(key));
      const std::string name = key.Scalar();
      const std::string field = view.field(name);
      if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
        std::string message = "unknown key";
        if (hint) {
          const std::string h = hint(name);
          if (!h.empty()) message += " (" + h + ")";
        }
        fail(key_line, field, message + "; allowed keys: " + join(allowed));
      }
      if (view.find(name)) fail(key_line, field, "duplicate key");
      view.entries.push_back({name, key_line, it->second});
      lines_[field] = key_line;
    }
    return view;
  }

  const Entry& require(const MapView& view, const std::string& key) const {
    const Entry* e = view.find(key);
    if (!e) fail(view.line, view.field(key), "missing required key");
    return *e;
  }

  double number(const YAML::Node& node, const std::string& field, int line) const {
    if (!node.IsScalar()) fail(line, field, "expected a number, got " + describeNode(node));
    if (node.Tag() == "!") {
      fail(line, field, "expected a number, got the quoted string \"" + clip(node.Scalar()) + "\"");
    }
    std::string text = node.Scalar();
    static const char* const kNonFinite[] = {".nan",  ".NaN",  ".NAN",  ".inf",  ".Inf",  ".INF",
                                             "+.inf", "+.Inf", "+.INF", "-.inf", "-.Inf", "-.INF"};
    for (const char* s : kNonFinite) {
      if (text == s) fail(line, field, "non-finite number " + text + " is not allowed");
    }
    std::size_t start = 0;
    if (!text.empty() && text[0] == '+') start = 1;  // from_chars does not take a '+' sign
    double value = 0.0;
    const char* first = text.data() + start;
    const char* last = text.data() + text.size();
    const auto result = std::from_chars(first, last, value, std::chars_format::general);
    if (result.ec == std::errc::result_out_of_range) {
      fail(line, field, "number " + clip(text) + " is out of range");
    }
    if (result.ec != std::errc() || result.ptr != last || first == last ||
        (start == 1 && (*first == '-' || *first == '+'))) {
      fail(line, field, "expected a number, got " + describeNode(node));
    }
    if (!std::isfinite(value)) fail(line, field, "non-finite number " + text + " is not allowed");
    return value;
  }

  double number(const MapView& view, const std::string& key) const {
    const Entry& e = require(view, key);
    return number(e.value, view.field(key), e.line);
  }

  double numberOr(const MapView& view, const std::string& key, double fallback) const {
    return view.find(key) ? number(view, key) : fallback;
  }

  std::uint64_t integer(const YAML::Node& node, const std::string& field, int line) const {
    if (!node.IsScalar() || node.Tag() == "!") {
      fail(line, field, "expected a non-negative integer, got " + describeNode(node));
    }
    const std::string& text = node.Scalar();
    std::size_t start = (!text.empty() && text[0] == '+') ? 1 : 0;
    if (!text.empty() && text[0] == '-') {
      fail(line, field, "must be a non-negative integer, got " + clip(text));
    }
    std::uint64_t value = 0;
    const char* first = text.data() + start;
    const char* last = text.data() + text.size();
    const auto result = std::from_chars(first, last, value, 10);
    if (result.ec == std::errc::result_out_of_range) {
      fail(line, field, "integer " + clip(text) + " is out of range");
    }
    if (result.ec != std::errc() || result.ptr != last || first == last) {
      fail(line, field, "expected a non-negative integer, got " + describeNode(node));
    }
    return value;
  }

  std::string string(const YAML::Node& node, const std::string& field, int line) const {
    if (!node.IsScalar()) fail(line, field, "expected a word, got " + describeNode(node));
    return node.Scalar();
  }

  std::string string(const MapView& view, const std::string& key) const {
    const Entry& e = require(view, key);
    return string(e.value, view.field(key), e.line);
  }

  // A list of exactly n numbers; components past n stay 0.
  Vec3 vector(const YAML::Node& node, const std::string& field, int line, int n) {
    if (!node.IsSequence()) {
      fail(line, field,
           "expected a list of " + std::to_string(n) + " numbers, got " + describeNode(node));
    }
    if (node.size() != static_cast<std::size_t>(n)) {
      fail(line, field,
           "expected " + std::to_string(n) + " numbers, got " + std::to_string(node.size()));
    }
    Vec3 v = Vec3::Zero();
    for (int d = 0; d < n; ++d) {
      const YAML::Node element = node[static_cast<std::size_t>(d)];
      const int element_line = lineOf(element) ? lineOf(element) : line;
      v[d] = number(element, field + "[" + std::to_string(d) + "]", element_line);
    }
    return v;
  }

  Vec3 vector(const MapView& view, const std::string& key, int n) {
    const Entry& e = require(view, key);
    return vector(e.value, view.field(key), e.line, n);
  }

  // A list of at most `limit` entries.
  void sequence(const YAML::Node& node, const std::string& field, int line, std::size_t limit,
                const char* what) const {
    if (!node.IsSequence())
      fail(line, field, std::string("expected a list of ") + what + ", got " + describeNode(node));
    if (node.size() > limit) {
      fail(line, field,
           "too many entries (" + std::to_string(node.size()) + ", limit " + std::to_string(limit) +
               ")");
    }
  }

  void record(const std::string& field, int line) { lines_[field] = line; }

 private:
  std::string file_;
  std::map<std::string, int> lines_;
};

std::string obstacleKeyHint(const std::string& key) {
  if (key == "angle") return "'angle' rotates 2D boxes; 3D shapes use rpy: [roll, pitch, yaw]";
  if (key == "rpy") return "'rpy' is for 3D shapes; a 2D box takes angle";
  if (key == "center") {
    return "a polygon's reference point is its vertex centroid; give vertices in world "
           "coordinates and no center";
  }
  return "";
}

Eigen::Matrix3d rotationZ(double angle) {
  return Eigen::AngleAxisd(angle, Vec3::UnitZ()).toRotationMatrix();
}

// R = Rz(yaw) * Ry(pitch) * Rx(roll).
Eigen::Matrix3d rotationRpy(const Vec3& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vec3::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Vec3::UnitX()))
      .toRotationMatrix();
}

// The `points` list of a waypoints or track motion, each point with its own line.
std::vector<Vec3> readPoints(Reader& r, const MapView& v, const std::string& field, int dim) {
  const Entry& pts = r.require(v, "points");
  const std::string pf = field + ".points";
  r.sequence(pts.value, pf, pts.line, loader::kMaxWaypoints, "points");
  std::vector<Vec3> points;
  for (std::size_t k = 0; k < pts.value.size(); ++k) {
    const YAML::Node p = pts.value[k];
    const std::string ef = pf + "[" + std::to_string(k) + "]";
    const int line = lineOf(p) ? lineOf(p) : pts.line;
    r.record(ef, line);
    points.push_back(r.vector(p, ef, line, dim));
  }
  return points;
}

MotionSpec readMotion(Reader& r, const Entry& entry, const std::string& field, int dim) {
  if (!entry.value.IsMap()) {
    r.fail(entry.line, field, "expected a map, got " + describeNode(entry.value));
  }
  // The allowed keys depend on the type, so find it first.
  YAML::Node type_node;
  bool has_type = false;
  int type_line = entry.line;
  for (auto it = entry.value.begin(); it != entry.value.end(); ++it) {
    if (it->first.IsScalar() && it->first.Scalar() == "type") {
      type_node = it->second;
      has_type = true;
      type_line = lineOf(it->first);
    }
  }
  if (!has_type) r.fail(entry.line, field + ".type", "missing required key");
  const std::string type = r.string(type_node, field + ".type", type_line);
  MotionSpec m;
  if (type == "static") {
    r.map(entry.value, field, entry.line, {"type"});
    m.kind = MotionKind::Static;
  } else if (type == "bounce") {
    const MapView v = r.map(entry.value, field, entry.line, {"type", "velocity", "lower", "upper"});
    m.kind = MotionKind::Bounce;
    m.velocity = r.vector(v, "velocity", dim);
    m.lower = r.vector(v, "lower", dim);
    m.upper = r.vector(v, "upper", dim);
  } else if (type == "random_acceleration") {
    const MapView v = r.map(entry.value, field, entry.line,
                            {"type", "initial_velocity", "max_acceleration", "max_speed"});
    m.kind = MotionKind::RandomAcceleration;
    if (v.find("initial_velocity")) m.initial_velocity = r.vector(v, "initial_velocity", dim);
    m.max_acceleration = r.number(v, "max_acceleration");
    m.max_speed = r.number(v, "max_speed");
  } else if (type == "waypoints") {
    const MapView v = r.map(entry.value, field, entry.line, {"type", "points", "speed"});
    m.kind = MotionKind::Waypoints;
    m.points = readPoints(r, v, field, dim);
    m.speed = r.number(v, "speed");
  } else if (type == "track") {
    const MapView v = r.map(entry.value, field, entry.line, {"type", "times", "points", "present"});
    m.kind = MotionKind::Track;
    const Entry& times = r.require(v, "times");
    r.sequence(times.value, field + ".times", times.line, loader::kMaxWaypoints, "times");
    for (std::size_t k = 0; k < times.value.size(); ++k) {
      const YAML::Node t = times.value[k];
      const std::string ef = field + ".times[" + std::to_string(k) + "]";
      const int line = lineOf(t) ? lineOf(t) : times.line;
      r.record(ef, line);
      m.times.push_back(r.number(t, ef, line));
    }
    m.points = readPoints(r, v, field, dim);
    if (!m.times.empty()) {
      m.present_from = m.times.front();
      m.present_until = m.times.back();
    }
    if (v.find("present")) {
      const Vec3 interval = r.vector(v, "present", 2);
      m.present_from = interval[0];
      m.present_until = interval[1];
    }
  } else {
    r.fail(type_line, field + ".type",
           "unknown motion type '" + clip(type) +
               "'; allowed: static, bounce, random_acceleration, waypoints, track");
  }
  return m;
}

Obstacle readObstacle(Reader& r, const YAML::Node& node, std::size_t index, int dim) {
  const std::string at = "obstacles[" + std::to_string(index) + "]";
  const int line = lineOf(node);
  if (!node.IsMap()) r.fail(line, at, "expected a map, got " + describeNode(node));
  Obstacle o;
  o.line = line;
  r.record(at, line);
  // The allowed keys depend on the shape, so read it first.
  YAML::Node shape_node;
  bool has_shape = false;
  int shape_line = line;
  for (auto it = node.begin(); it != node.end(); ++it) {
    if (it->first.IsScalar() && it->first.Scalar() == "shape") {
      shape_node = it->second;
      has_shape = true;
      shape_line = lineOf(it->first);
    }
  }
  if (!has_shape) r.fail(line, at + ".shape", "missing required key");
  const std::string shape = r.string(shape_node, at + ".shape", shape_line);
  std::vector<std::string> allowed = {"name", "shape", "motion"};
  if (dim == 2) {
    if (shape == "circle") {
      o.shape.kind = ShapeKind::Circle;
      allowed.insert(allowed.end(), {"radius", "center"});
    } else if (shape == "box") {
      o.shape.kind = ShapeKind::Box2D;
      allowed.insert(allowed.end(), {"size", "center", "angle"});
    } else if (shape == "polygon") {
      o.shape.kind = ShapeKind::Polygon;
      allowed.insert(allowed.end(), {"vertices"});
    } else {
      const bool other = shape == "sphere" || shape == "cylinder" || shape == "capsule";
      r.fail(shape_line, at + ".shape",
             (other ? "shape '" + clip(shape) + "' is only valid in 3D scenes"
                    : "unknown shape '" + clip(shape) + "'") +
                 "; 2D shapes: circle, box, polygon");
    }
  } else {
    if (shape == "sphere") {
      o.shape.kind = ShapeKind::Sphere;
      allowed.insert(allowed.end(), {"radius", "center"});
    } else if (shape == "box") {
      o.shape.kind = ShapeKind::Box3D;
      allowed.insert(allowed.end(), {"size", "center", "rpy"});
    } else if (shape == "cylinder" || shape == "capsule") {
      o.shape.kind = shape == "cylinder" ? ShapeKind::Cylinder : ShapeKind::Capsule;
      allowed.insert(allowed.end(), {"radius", "length", "center", "rpy"});
    } else {
      const bool other = shape == "circle" || shape == "polygon";
      r.fail(shape_line, at + ".shape",
             (other ? "shape '" + clip(shape) + "' is only valid in 2D scenes"
                    : "unknown shape '" + clip(shape) + "'") +
                 "; 3D shapes: sphere, box, cylinder, capsule");
    }
  }
  const MapView m = r.map(node, at, line, allowed, obstacleKeyHint);
  o.name = m.find("name") ? r.string(m, "name") : "obstacle_" + std::to_string(index);
  switch (o.shape.kind) {
    case ShapeKind::Circle:
    case ShapeKind::Sphere:
      o.shape.radius = r.number(m, "radius");
      o.center = r.vector(m, "center", dim);
      break;
    case ShapeKind::Box2D:
      o.shape.size = r.vector(m, "size", 2);
      o.center = r.vector(m, "center", 2);
      o.rotation = rotationZ(r.numberOr(m, "angle", 0.0));
      break;
    case ShapeKind::Box3D:
      o.shape.size = r.vector(m, "size", 3);
      o.center = r.vector(m, "center", 3);
      if (m.find("rpy")) o.rotation = rotationRpy(r.vector(m, "rpy", 3));
      break;
    case ShapeKind::Cylinder:
    case ShapeKind::Capsule:
      o.shape.radius = r.number(m, "radius");
      o.shape.length = r.number(m, "length");
      o.center = r.vector(m, "center", 3);
      if (m.find("rpy")) o.rotation = rotationRpy(r.vector(m, "rpy", 3));
      break;
    case ShapeKind::Polygon: {
      const Entry& e = r.require(m, "vertices");
      const std::string vf = at + ".vertices";
      r.sequence(e.value, vf, e.line, loader::kMaxVertices, "vertices");
      std::vector<Eigen::Vector2d> world;
      for (std::size_t k = 0; k < e.value.size(); ++k) {
        const YAML::Node p = e.value[k];
        const std::string ef = vf + "[" + std::to_string(k) + "]";
        const int pline = lineOf(p) ? lineOf(p) : e.line;
        world.push_back(r.vector(p, ef, pline, 2).head<2>());
        // Range first: the geometry checks below would overflow on huge vertices.
        for (int d = 0; d < 2; ++d) {
          const std::string problem = loader::coordinateProblem(d, world.back()[d]);
          if (!problem.empty()) r.fail(pline, ef, problem);
        }
      }
      // Geometry is checked on the vertices as written (either orientation); then they are
      // stored counter-clockwise around their centroid, the form Scene.h promises.
      const std::string problem = loader::polygonProblem(world);
      if (!problem.empty()) r.fail(e.line, vf, problem);
      if (loader::signedArea(world) < 0.0) std::reverse(world.begin(), world.end());
      Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
      for (const auto& v : world) centroid += v;
      centroid /= static_cast<double>(world.size());
      o.center = Vec3(centroid.x(), centroid.y(), 0.0);
      for (auto& v : world) o.shape.vertices.push_back(v - centroid);
      break;
    }
  }
  if (const Entry* e = m.find("motion")) o.motion = readMotion(r, *e, at + ".motion", dim);
  return o;
}

Scene buildScene(Reader& r, const YAML::Node& root) {
  if (!root.IsMap()) {
    r.fail(lineOf(root), "",
           "the top level must be a map of scene keys, got " + describeNode(root));
  }
  const MapView top = r.map(root, "", lineOf(root),
                            {"name", "workspace", "robot", "start", "goal", "horizon", "noise",
                             "seed", "obstacles", "map"});
  Scene s;
  s.name = r.string(top, "name");
  if (!loader::isValidName(s.name)) {
    r.fail(r.require(top, "name").line, "name",
           "must match [A-Za-z0-9_-]+, got '" + clip(s.name) + "'");
  }

  const Entry& ws_entry = r.require(top, "workspace");
  const MapView ws =
      r.map(ws_entry.value, "workspace", ws_entry.line, {"dimension", "lower", "upper"});
  const Entry& dim_entry = r.require(ws, "dimension");
  const std::uint64_t dim64 = r.integer(dim_entry.value, "workspace.dimension", dim_entry.line);
  if (dim64 != 2 && dim64 != 3) {
    r.fail(dim_entry.line, "workspace.dimension", "must be 2 or 3, got " + std::to_string(dim64));
  }
  const int dim = static_cast<int>(dim64);
  s.workspace.dimension = dim;
  s.workspace.lower = r.vector(ws, "lower", dim);
  s.workspace.upper = r.vector(ws, "upper", dim);

  const Entry& robot_entry = r.require(top, "robot");
  const MapView robot =
      r.map(robot_entry.value, "robot", robot_entry.line, {"radius", "max_speed"});
  s.robot.radius = r.number(robot, "radius");
  s.robot.max_speed = r.numberOr(robot, "max_speed", 3.0);

  s.start = r.vector(top, "start", dim);
  s.goal = r.vector(top, "goal", dim);

  const Entry& hz_entry = r.require(top, "horizon");
  const MapView hz = r.map(hz_entry.value, "horizon", hz_entry.line, {"duration", "dt"});
  s.horizon.duration = r.number(hz, "duration");
  s.horizon.dt = r.number(hz, "dt");

  if (const Entry* e = top.find("noise")) {
    const MapView noise = r.map(e->value, "noise", e->line, {"execution", "localization"});
    s.noise.execution = r.numberOr(noise, "execution", 0.0);
    s.noise.localization = r.numberOr(noise, "localization", 0.0);
  }
  if (const Entry* e = top.find("seed")) s.seed = r.integer(e->value, "seed", e->line);

  if (const Entry* e = top.find("obstacles")) {
    // `obstacles:` with nothing after it reads as an empty list.
    if (!e->value.IsNull()) {
      r.sequence(e->value, "obstacles", e->line, loader::kMaxObstacles, "obstacles");
      s.obstacles.reserve(e->value.size());
      for (std::size_t i = 0; i < e->value.size(); ++i) {
        s.obstacles.push_back(readObstacle(r, e->value[i], i, dim));
      }
    }
  }
  if (const Entry* e = top.find("map"))
    s.map = loader::readMap(e->value, r.file(), e->line, s.workspace);
  return s;
}

}  // namespace

Scene parseScene(const std::string& yaml_text, const std::string& file) {
  try {
    prescan(yaml_text, file);
    Reader reader(file);
    // prescan has made sure there is one document and no anchor or alias. YAML::Load reads the
    // first document only (YAML::LoadAll never returns on some malformed inputs in yaml-cpp 0.7,
    // a leading ',' for one: it reports an endless series of empty documents).
    const YAML::Node root = YAML::Load(yaml_text);
    Scene s = buildScene(reader, root);
    loader::checkSceneRules(s, file,
                            [&reader](const std::string& field) { return reader.lineFor(field); });
    return s;
  } catch (const SceneError&) {
    throw;
  } catch (const YAML::Exception& e) {
    // e.what() repeats the position as "yaml-cpp: error at line L, column C: msg"; keep only msg.
    const int line = e.mark.line >= 0 ? e.mark.line + 1 : 0;
    throw SceneError(file, line, "", "YAML syntax error: " + e.msg);
  } catch (const std::bad_alloc&) {
    throw SceneError(file, 0, "", "out of memory while reading the scene");
  } catch (const std::exception& e) {
    throw SceneError(file, 0, "", std::string("cannot read the scene: ") + e.what());
  } catch (...) {
    throw SceneError(file, 0, "", "cannot read the scene: unknown error");
  }
}

Scene loadScene(const std::string& path) {
  std::string text;
  try {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw SceneError(path, 0, "", std::string("cannot open: ") + std::strerror(errno));
    // Read at most one byte past the limit so a huge file is rejected without reading it all.
    text.resize(kMaxSceneFileBytes + 1);
    in.read(&text[0], static_cast<std::streamsize>(text.size()));
    if (in.bad()) throw SceneError(path, 0, "", "cannot read the file");
    text.resize(static_cast<std::size_t>(in.gcount()));
    if (text.empty() && !in.eof()) throw SceneError(path, 0, "", "cannot read the file");
  } catch (const SceneError&) {
    throw;
  } catch (const std::exception& e) {
    throw SceneError(path, 0, "", std::string("cannot read the file: ") + e.what());
  }
  Scene s = parseScene(text, path);
  s.source_file = path;
  return s;
}

void validateScene(const Scene& scene) {
  const std::string file = scene.source_file.empty() ? "<scene>" : scene.source_file;
  // Built in code there is no line per field; an obstacle's own line is the best we have.
  loader::checkSceneRules(scene, file, [&scene](const std::string& field) {
    if (field.rfind("obstacles[", 0) != 0) return 0;
    const std::size_t index = std::strtoull(field.c_str() + 10, nullptr, 10);
    return index < scene.obstacles.size() ? scene.obstacles[index].line : 0;
  });
}

// ---- writing
// -------------------------------------------------------------------------------------

namespace {

std::string vec(const Vec3& v, int n) {
  std::string out = "[";
  for (int d = 0; d < n; ++d) out += (d ? ", " : "") + formatNumber(v[d]);
  return out + "]";
}

std::string nameText(const std::string& name) {
  // Plain unless YAML would read it as null or an indicator.
  if (name == "null" || name == "Null" || name == "NULL" || name.empty() || name[0] == '-') {
    return "\"" + name + "\"";
  }
  return name;
}

// Inverse of rotationRpy: R = Rz(yaw) Ry(pitch) Rx(roll).
Vec3 rpyOf(const Eigen::Matrix3d& r) {
  const double pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  if (std::abs(r(2, 0)) < 1.0 - 1e-12) {
    return Vec3(std::atan2(r(2, 1), r(2, 2)), pitch, std::atan2(r(1, 0), r(0, 0)));
  }
  // Gimbal lock: only roll -/+ yaw is defined; put it all in yaw.
  return Vec3(0.0, pitch, std::atan2(-r(0, 1), r(1, 1)));
}

}  // namespace

std::string toYaml(const Scene& s) {
  const int dim = s.dimension();
  std::ostringstream out;
  out << "name: " << nameText(s.name) << "\n";
  out << "workspace: {dimension: " << dim << ", lower: " << vec(s.workspace.lower, dim)
      << ", upper: " << vec(s.workspace.upper, dim) << "}\n";
  out << "robot: {radius: " << formatNumber(s.robot.radius)
      << ", max_speed: " << formatNumber(s.robot.max_speed) << "}\n";
  out << "start: " << vec(s.start, dim) << "\n";
  out << "goal: " << vec(s.goal, dim) << "\n";
  out << "horizon: {duration: " << formatNumber(s.horizon.duration)
      << ", dt: " << formatNumber(s.horizon.dt) << "}\n";
  out << "noise: {execution: " << formatNumber(s.noise.execution)
      << ", localization: " << formatNumber(s.noise.localization) << "}\n";
  out << "seed: " << s.seed << "\n";
  if (s.map) out << loader::mapYaml(*s.map);
  if (s.obstacles.empty()) {
    out << "obstacles: []\n";
    return out.str();
  }
  out << "obstacles:\n";
  for (const Obstacle& o : s.obstacles) {
    out << "  - {name: " << nameText(o.name) << ", shape: " << toString(o.shape.kind);
    switch (o.shape.kind) {
      case ShapeKind::Circle:
      case ShapeKind::Sphere:
        out << ", radius: " << formatNumber(o.shape.radius) << ", center: " << vec(o.center, dim);
        break;
      case ShapeKind::Box2D:
        out << ", size: " << vec(o.shape.size, 2) << ", center: " << vec(o.center, 2)
            << ", angle: " << formatNumber(std::atan2(o.rotation(1, 0), o.rotation(0, 0)));
        break;
      case ShapeKind::Box3D:
        out << ", size: " << vec(o.shape.size, 3) << ", center: " << vec(o.center, 3)
            << ", rpy: " << vec(rpyOf(o.rotation), 3);
        break;
      case ShapeKind::Cylinder:
      case ShapeKind::Capsule:
        out << ", radius: " << formatNumber(o.shape.radius)
            << ", length: " << formatNumber(o.shape.length) << ", center: " << vec(o.center, 3)
            << ", rpy: " << vec(rpyOf(o.rotation), 3);
        break;
      case ShapeKind::Polygon: {
        // Vertices are written in world coordinates; the loader recovers the centroid.
        out << ", vertices: [";
        for (std::size_t k = 0; k < o.shape.vertices.size(); ++k) {
          const Vec3 w = o.center + Vec3(o.shape.vertices[k].x(), o.shape.vertices[k].y(), 0.0);
          out << (k ? ", " : "") << vec(w, 2);
        }
        out << "]";
        break;
      }
    }
    const MotionSpec& m = o.motion;
    switch (m.kind) {
      case MotionKind::Static:
        break;
      case MotionKind::Bounce:
        out << ", motion: {type: bounce, velocity: " << vec(m.velocity, dim)
            << ", lower: " << vec(m.lower, dim) << ", upper: " << vec(m.upper, dim) << "}";
        break;
      case MotionKind::RandomAcceleration:
        out << ", motion: {type: random_acceleration, initial_velocity: "
            << vec(m.initial_velocity, dim)
            << ", max_acceleration: " << formatNumber(m.max_acceleration)
            << ", max_speed: " << formatNumber(m.max_speed) << "}";
        break;
      case MotionKind::Waypoints:
        out << ", motion: {type: waypoints, points: [";
        for (std::size_t k = 0; k < m.points.size(); ++k)
          out << (k ? ", " : "") << vec(m.points[k], dim);
        out << "], speed: " << formatNumber(m.speed) << "}";
        break;
      case MotionKind::Track:
        out << ", motion: {type: track, times: [";
        for (std::size_t k = 0; k < m.times.size(); ++k)
          out << (k ? ", " : "") << formatNumber(m.times[k]);
        out << "], points: [";
        for (std::size_t k = 0; k < m.points.size(); ++k)
          out << (k ? ", " : "") << vec(m.points[k], dim);
        out << "]";
        if (!m.times.empty() &&
            (m.present_from != m.times.front() || m.present_until != m.times.back())) {
          out << ", present: [" << formatNumber(m.present_from) << ", "
              << formatNumber(m.present_until) << "]";
        }
        out << "}";
        break;
    }
    out << "}\n";
  }
  return out.str();
}

}  // namespace posh::scene
