// The `map:` entry of a scene: a ROS map_server YAML file (image, resolution, origin, negate,
// occupied_thresh, free_thresh, mode), named by path relative to the scene file, or the same keys
// inline. POSH adds `unknown: occupied | free` (default occupied) and, for a named file,
// `map: {file: F, unknown: free}`. Only map_server's trinary mode is read.

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <system_error>
#include <utility>
#include <vector>

#include "LoaderRules.h"
#include "MapLoader.h"
#include "posh/scene/SceneLoader.h"

namespace posh::scene::loader {

namespace {

constexpr std::size_t kMaxMapYamlBytes = std::size_t{64} << 10;  // a map YAML is a few lines
constexpr int kMaxMapYamlNesting = 16;

int lineOfNode(const YAML::Node& n, int fallback) {
  return n.Mark().line >= 0 ? n.Mark().line + 1 : fallback;
}

// One YAML map being read, with its file for the messages and its keys checked.
struct Keys {
  std::string file;
  std::string prefix;  // "map." inline in the scene, "" in a map file
  int line = 0;
  std::vector<std::pair<std::string, YAML::Node>> entries;
  std::vector<int> lines;

  [[noreturn]] void fail(int at, const std::string& key, const std::string& message) const {
    throw SceneError(file, at, prefix + key, message);
  }
  const YAML::Node* find(const std::string& key, int* at = nullptr) const {
    for (std::size_t k = 0; k < entries.size(); ++k) {
      if (entries[k].first == key) {
        if (at) *at = lines[k];
        return &entries[k].second;
      }
    }
    return nullptr;
  }
  double number(const std::string& key, double fallback, bool required = false) const {
    int at = line;
    const YAML::Node* n = find(key, &at);
    if (!n) {
      if (required) fail(line, key, "missing required key");
      return fallback;
    }
    return numberOf(*n, key, at);
  }
  double numberOf(const YAML::Node& n, const std::string& key, int at) const {
    if (!n.IsScalar() || n.Tag() == "!") fail(at, key, "expected a number");
    const std::string& text = n.Scalar();
    const std::size_t start = (!text.empty() && text[0] == '+') ? 1 : 0;
    double v = 0.0;
    const char* first = text.data() + start;
    const char* last = text.data() + text.size();
    const auto r = std::from_chars(first, last, v, std::chars_format::general);
    if (r.ec != std::errc() || r.ptr != last || first == last) {
      fail(at, key, "expected a number, got '" + text + "'");
    }
    if (!std::isfinite(v)) fail(at, key, "must be a finite number, got '" + text + "'");
    return v;
  }
  std::string word(const std::string& key, int* at) const {
    const YAML::Node* n = find(key, at);
    if (!n) return "";
    if (!n->IsScalar()) fail(*at, key, "expected a word");
    return n->Scalar();
  }
};

Keys readKeys(const YAML::Node& node, const std::string& file, const std::string& prefix, int line,
              const std::vector<std::string>& allowed) {
  Keys k{file, prefix, line, {}, {}};
  if (!node.IsMap()) {
    throw SceneError(file, line, prefix.empty() ? "" : prefix.substr(0, prefix.size() - 1),
                     "expected a map of map_server keys");
  }
  for (auto it = node.begin(); it != node.end(); ++it) {
    const int at = lineOfNode(it->first, line);
    if (!it->first.IsScalar()) k.fail(at, "", "keys must be plain words");
    const std::string key = it->first.Scalar();
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      k.fail(at, key, "unknown key; allowed keys: " + list);
    }
    if (k.find(key)) k.fail(at, key, "duplicate key");
    k.entries.emplace_back(key, it->second);
    k.lines.push_back(at);
  }
  return k;
}

YAML::Node loadMapYaml(const std::string& path, const std::string& scene_file, int scene_line) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw SceneError(scene_file, scene_line, "map",
                     "cannot open map file '" + path + "': " + std::strerror(errno));
  }
  std::string text(kMaxMapYamlBytes + 1, '\0');
  in.read(&text[0], static_cast<std::streamsize>(text.size()));
  if (in.bad()) throw SceneError(path, 0, "", "cannot read the map file");
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > kMaxMapYamlBytes) {
    throw SceneError(path, 0, "",
                     "map file over the limit of " + std::to_string(kMaxMapYamlBytes) + " bytes");
  }
  // Conservative nesting bound before yaml-cpp's recursive parser sees the text.
  int depth = 0, line = 1;
  for (const char c : text) {
    if (c == '\n') ++line;
    if (c == '[' || c == '{') {
      if (++depth > kMaxMapYamlNesting) throw SceneError(path, line, "", "nesting too deep");
    }
  }
  try {
    YAML::Node root = YAML::Load(text);
    if (!root.IsMap()) throw SceneError(path, 1, "", "expected a map of map_server keys");
    return root;
  } catch (const YAML::Exception& e) {
    throw SceneError(path, e.mark.line >= 0 ? e.mark.line + 1 : 0, "",
                     "YAML syntax error: " + e.msg);
  }
}

std::string resolve(const std::string& relative, const std::string& against_file) {
  const std::filesystem::path p(relative);
  if (p.is_absolute() || against_file.empty() || against_file[0] == '<') return relative;
  return (std::filesystem::path(against_file).parent_path() / p).lexically_normal().string();
}

}  // namespace

std::shared_ptr<const OccupancyMap> readMap(const YAML::Node& node, const std::string& scene_file,
                                            int line, const Workspace& workspace) {
  if (workspace.dimension != 2) {
    throw SceneError(scene_file, line, "map", "occupancy maps need a 2D workspace");
  }
  MapSpec spec;
  std::string unknown;
  int unknown_line = line;
  std::string unknown_file = scene_file;
  Keys keys;
  const std::vector<std::string> map_keys = {"image",           "resolution",  "origin", "negate",
                                             "occupied_thresh", "free_thresh", "mode",   "unknown"};
  if (node.IsScalar() || (node.IsMap() && node["file"])) {
    // A named map_server file, optionally with the scene's own `unknown`.
    std::string ref;
    if (node.IsScalar()) {
      ref = node.Scalar();
    } else {
      const Keys outer = readKeys(node, scene_file, "map.", line, {"file", "unknown"});
      int at = line;
      ref = outer.word("file", &at);
      unknown = outer.word("unknown", &unknown_line);
    }
    if (ref.empty()) throw SceneError(scene_file, line, "map", "empty map file name");
    spec.reference = ref;
    spec.yaml_path = resolve(ref, scene_file);
    const YAML::Node root = loadMapYaml(spec.yaml_path, scene_file, line);
    keys = readKeys(root, spec.yaml_path, "", 1, map_keys);
    if (unknown.empty()) {
      unknown = keys.word("unknown", &unknown_line);
      unknown_file = spec.yaml_path;
    }
  } else {
    keys = readKeys(node, scene_file, "map.", line, map_keys);
    unknown = keys.word("unknown", &unknown_line);
  }
  const std::string& file = keys.file;
  int at = keys.line;
  if (!keys.find("image", &at)) keys.fail(keys.line, "image", "missing required key");
  spec.image = keys.word("image", &at);
  if (spec.image.empty()) keys.fail(at, "image", "empty image file name");
  const int image_line = at;
  spec.image_path = resolve(spec.image, file);

  spec.resolution = keys.number("resolution", 0.0, true);
  keys.find("resolution", &at);
  const int resolution_line = at;
  if (!(spec.resolution > 0.0)) {
    keys.fail(at, "resolution", "must be > 0 [m per cell], got " + formatNumber(spec.resolution));
  }
  if (spec.resolution < limits::kMinMapResolution || spec.resolution > limits::kMaxMapResolution) {
    keys.fail(at, "resolution",
              "must be in [" + numberText(limits::kMinMapResolution) + ", " +
                  numberText(limits::kMaxMapResolution) + "] m per cell, got " +
                  numberText(spec.resolution));
  }
  const YAML::Node* origin = keys.find("origin", &at);
  if (!origin) keys.fail(keys.line, "origin", "missing required key");
  if (!origin->IsSequence() || (origin->size() != 3 && origin->size() != 2)) {
    keys.fail(at, "origin", "expected [x, y, yaw]");
  }
  for (std::size_t d = 0; d < origin->size(); ++d) {
    spec.origin[static_cast<int>(d)] =
        keys.numberOf((*origin)[d], "origin[" + std::to_string(d) + "]", at);
  }
  for (int d = 0; d < 2; ++d) {
    const std::string problem = coordinateProblem(d, spec.origin[d]);
    if (!problem.empty()) keys.fail(at, "origin", problem);
  }
  const int origin_line = at;
  for (int d = 0; d < 2; ++d) {
    if (spec.origin[d] < workspace.lower[d] || spec.origin[d] > workspace.upper[d]) {
      keys.fail(at, "origin",
                "(" + formatNumber(spec.origin.x()) + ", " + formatNumber(spec.origin.y()) +
                    ") lies outside the workspace [" + formatNumber(workspace.lower.x()) + ", " +
                    formatNumber(workspace.upper.x()) + "] x [" +
                    formatNumber(workspace.lower.y()) + ", " + formatNumber(workspace.upper.y()) +
                    "]");
    }
  }
  if (const YAML::Node* n = keys.find("negate", &at)) {
    const std::string t = n->IsScalar() ? n->Scalar() : "";
    if (t == "0" || t == "false") {
      spec.negate = false;
    } else if (t == "1" || t == "true") {
      spec.negate = true;
    } else {
      keys.fail(at, "negate", "expected 0 or 1");
    }
  }
  spec.occupied_thresh = keys.number("occupied_thresh", spec.occupied_thresh);
  spec.free_thresh = keys.number("free_thresh", spec.free_thresh);
  keys.find("free_thresh", &at);
  if (!(spec.free_thresh >= 0.0 && spec.free_thresh <= spec.occupied_thresh &&
        spec.occupied_thresh <= 1.0)) {
    keys.fail(at, "free_thresh", "need 0 <= free_thresh <= occupied_thresh <= 1");
  }
  at = keys.line;
  const std::string mode = keys.word("mode", &at);
  if (!mode.empty() && mode != "trinary") {
    keys.fail(at, "mode", "only map_server's trinary mode is read, got '" + mode + "'");
  }
  if (unknown == "free") {
    spec.unknown_is_occupied = false;
  } else if (!unknown.empty() && unknown != "occupied") {
    throw SceneError(unknown_file, unknown_line, keys.prefix + "unknown",
                     "expected occupied or free, got '" + unknown + "'");
  }
  {
    std::ifstream probe(spec.image_path, std::ios::binary);
    if (!probe) {
      keys.fail(image_line, "image",
                "cannot open '" + spec.image_path + "': " + std::strerror(errno));
    }
  }
  const PgmImage image = readPgm(spec.image_path);
  // The origin is in range; the far corners depend on the size and the resolution too (checked
  // before the distance field is built).
  const double c = std::cos(spec.origin.z()), s = std::sin(spec.origin.z());
  const double w = image.width * spec.resolution, h = image.height * spec.resolution;
  for (const auto& [u, v] : {std::pair{w, 0.0}, std::pair{w, h}, std::pair{0.0, h}}) {
    const Eigen::Vector2d corner(spec.origin.x() + c * u - s * v, spec.origin.y() + s * u + c * v);
    for (int d = 0; d < 2; ++d) {
      if (coordinateProblem(d, corner[d]).empty()) continue;
      keys.fail(resolution_line, "resolution",
                std::to_string(image.width) + " x " + std::to_string(image.height) + " cells of " +
                    numberText(spec.resolution) + " m from the origin (line " +
                    std::to_string(origin_line) + ") reach (" + numberText(corner.x()) + ", " +
                    numberText(corner.y()) + "), outside the scene range [-" +
                    numberText(limits::kMaxCoordinate) + ", " + numberText(limits::kMaxCoordinate) +
                    "] m");
    }
  }
  return OccupancyMap::fromImage(image, std::move(spec));
}

std::string mapYaml(const OccupancyMap& map) {
  const MapSpec& s = map.spec();
  const char* unknown = s.unknown_is_occupied ? "occupied" : "free";
  if (!s.reference.empty()) {
    return "map: {file: " + s.reference + ", unknown: " + unknown + "}\n";
  }
  return "map: {image: " + s.image + ", resolution: " + formatNumber(s.resolution) + ", origin: [" +
         formatNumber(s.origin.x()) + ", " + formatNumber(s.origin.y()) + ", " +
         formatNumber(s.origin.z()) + "], negate: " + (s.negate ? "1" : "0") +
         ", occupied_thresh: " + formatNumber(s.occupied_thresh) +
         ", free_thresh: " + formatNumber(s.free_thresh) + ", unknown: " + unknown + "}\n";
}

}  // namespace posh::scene::loader

namespace posh::scene {

std::shared_ptr<const OccupancyMap> loadMapFile(const std::string& yaml_path) {
  Workspace anywhere;
  anywhere.dimension = 2;
  anywhere.lower = Vec3::Constant(-std::numeric_limits<double>::max());
  anywhere.upper = Vec3::Constant(std::numeric_limits<double>::max());
  if (!std::ifstream(yaml_path)) {
    throw SceneError(yaml_path, 0, "", std::string("cannot open: ") + std::strerror(errno));
  }
  // Resolved against the current folder: the path is used as given.
  return loader::readMap(YAML::Node(yaml_path), "", 0, anywhere);
}

std::shared_ptr<const OccupancyMap> mapWrittenFrom(const OccupancyMap& map,
                                                   const std::string& folder) {
  namespace fs = std::filesystem;
  const fs::path base = fs::absolute(folder.empty() ? fs::current_path() : fs::path(folder));
  MapSpec spec = map.spec();
  if (!spec.reference.empty() && !spec.yaml_path.empty()) {
    spec.reference = fs::relative(fs::absolute(spec.yaml_path), base).string();
  } else if (spec.reference.empty() && !spec.image_path.empty()) {
    spec.image = fs::relative(fs::absolute(spec.image_path), base).string();
  }
  std::vector<OccupancyMap::Cell> cells;
  cells.reserve(static_cast<std::size_t>(map.width()) * map.height());
  for (int j = 0; j < map.height(); ++j)
    for (int i = 0; i < map.width(); ++i) cells.push_back(map.cell(i, j));
  return std::make_shared<const OccupancyMap>(map.width(), map.height(), std::move(cells), spec);
}

}  // namespace posh::scene
