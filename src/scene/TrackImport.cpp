// Reading frame/id/x/y track files and cutting them into time windows.

#include "posh/scene/TrackImport.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include "posh/scene/SceneLoader.h"

namespace posh::scene {

namespace {

constexpr std::size_t kMaxNotes = 12;

void note(TrackReport& r, const std::string& text) {
  if (r.notes.size() < kMaxNotes) {
    r.notes.push_back(text);
  } else if (r.notes.size() == kMaxNotes) {
    r.notes.push_back("... (further events counted, not listed)");
  }
}

// Number token: a finite or non-finite double ("nan", "inf" accepted here so that they can be
// reported rather than treated as malformed).
bool parseToken(const std::string& t, double& v) {
  if (t.empty()) return false;
  const char* first = t.data() + (t[0] == '+' ? 1 : 0);
  const char* last = t.data() + t.size();
  const auto r = std::from_chars(first, last, v, std::chars_format::general);
  return r.ec == std::errc() && r.ptr == last;
}

std::string fmt(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

struct Observation {
  double frame;
  Eigen::Vector2d p;
  int line;
};

// Where frame, id, x and y are in a row, and how many fields a row has (0: at least 4).
struct Layout {
  std::size_t frame = 0, id = 1, x = 2, y = 3;
  std::size_t fields = 0;
  std::string text = "frame id x y";
};

Layout layoutOf(const std::vector<std::string>& columns) {
  Layout l;
  if (columns.empty()) return l;
  const auto checked = parseTrackColumns([&] {
    std::string joined;
    for (const auto& c : columns) joined += (joined.empty() ? "" : " ") + c;
    return joined;
  }());
  for (std::size_t i = 0; i < checked.size(); ++i) {
    if (checked[i] == "frame") l.frame = i;
    if (checked[i] == "id") l.id = i;
    if (checked[i] == "x") l.x = i;
    if (checked[i] == "y") l.y = i;
  }
  l.fields = checked.size();
  l.text.clear();
  for (const auto& c : checked) l.text += (l.text.empty() ? "" : " ") + c;
  return l;
}

}  // namespace

std::vector<std::string> parseTrackColumns(const std::string& text) {
  std::string spaced = text;
  for (char& ch : spaced) {
    if (ch == ',' || ch == '\t') ch = ' ';
  }
  std::istringstream in(spaced);
  std::vector<std::string> names;
  std::string name;
  while (in >> name) {
    if (names.size() == kMaxTrackColumns) {
      throw std::invalid_argument("more than " + std::to_string(kMaxTrackColumns) + " columns");
    }
    names.push_back(name);
  }
  for (const char* required : {"frame", "id", "x", "y"}) {
    const auto n = std::count(names.begin(), names.end(), required);
    if (n == 0) {
      throw std::invalid_argument("the columns '" + text + "' name no '" + required +
                                  "' (needed: frame, id, x and y, once each)");
    }
    if (n > 1) {
      throw std::invalid_argument("the columns '" + text + "' name '" + required + "' " +
                                  std::to_string(n) + " times");
    }
  }
  return names;
}

std::string TrackReport::summary() const {
  std::ostringstream o;
  o << lines << " observations of " << people << " people; " << imported << " tracks imported";
  if (dropped_nonfinite) o << "; " << dropped_nonfinite << " non-finite positions dropped";
  if (dropped_duplicates) o << "; " << dropped_duplicates << " duplicate frames dropped";
  if (reappearances) o << "; " << reappearances << " reappearances split into new tracks";
  if (outside_window) o << "; " << outside_window << " tracks outside the window";
  return o.str();
}

std::vector<TrackSegment> readTracks(const std::string& path, const TrackReadOptions& options,
                                     TrackReport& report) {
  if (!std::isfinite(options.fps) || !(options.fps > 0.0)) {
    throw SceneError(path, 0, "fps", "the frame rate must be > 0, got " + fmt(options.fps));
  }
  if (!std::isfinite(options.scale) || !(options.scale > 0.0) || !std::isfinite(options.rotation) ||
      !options.translation.allFinite()) {
    throw SceneError(path, 0, "transform", "needs a finite scale > 0, rotation and translation");
  }
  Layout layout;
  try {
    layout = layoutOf(options.columns);
  } catch (const std::invalid_argument& e) {
    throw SceneError(path, 0, "columns", e.what());
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(path, 0, "", std::string("cannot open: ") + std::strerror(errno));
  const double c = std::cos(options.rotation), s = std::sin(options.rotation);
  std::map<std::string, std::vector<Observation>> by_id;
  std::size_t bytes = 0, count = 0;
  std::string text;
  int line = 0;
  while (std::getline(in, text)) {
    ++line;
    bytes += text.size() + 1;
    if (bytes > kMaxTrackFileBytes) {
      throw SceneError(path, line, "",
                       "file over the limit of " + std::to_string(kMaxTrackFileBytes) + " bytes");
    }
    for (char& ch : text) {
      if (ch == ',' || ch == '\t' || ch == '\r') ch = ' ';
    }
    std::istringstream fields(text);
    std::vector<std::string> f;
    std::string tok;
    // At most one field more than needed, to tell a row that is too long.
    const std::size_t keep = layout.fields > 0 ? layout.fields + 1 : 4;
    while (fields >> tok && f.size() < keep) f.push_back(tok);
    if (f.empty() || f[0][0] == '#') continue;
    if (layout.fields == 0 && f.size() < 4) {
      throw SceneError(path, line, "",
                       "expected at least 4 fields (frame id x y, then any more), got " +
                           std::to_string(f.size()));
    }
    if (layout.fields > 0 && f.size() != layout.fields) {
      throw SceneError(
          path, line, "",
          "expected " + std::to_string(layout.fields) + " fields (" + layout.text + "), got " +
              (f.size() > layout.fields ? std::string("more") : std::to_string(f.size())));
    }
    double frame = 0.0, x = 0.0, y = 0.0;
    const std::string& id = f[layout.id];
    if (!parseToken(f[layout.frame], frame) || !std::isfinite(frame)) {
      throw SceneError(path, line, "frame",
                       "expected a finite number, got '" + f[layout.frame] + "'");
    }
    if (!parseToken(f[layout.x], x))
      throw SceneError(path, line, "x", "expected a number, got '" + f[layout.x] + "'");
    if (!parseToken(f[layout.y], y))
      throw SceneError(path, line, "y", "expected a number, got '" + f[layout.y] + "'");
    if (++count > kMaxTrackObservations) {
      throw SceneError(path, line, "",
                       "more than " + std::to_string(kMaxTrackObservations) + " observations");
    }
    ++report.lines;
    if (!std::isfinite(x) || !std::isfinite(y)) {
      ++report.dropped_nonfinite;
      note(report,
           path + ":" + std::to_string(line) + ": person " + id + ": non-finite position dropped");
      continue;
    }
    const Eigen::Vector2d p =
        options.scale * Eigen::Vector2d(c * x - s * y, s * x + c * y) + options.translation;
    by_id[id].push_back({frame, p, line});
  }
  if (in.bad()) throw SceneError(path, line, "", "cannot read the file");
  report.people = by_id.size();
  // The file's frame step: the smallest positive difference between an id's frames.
  double step = std::numeric_limits<double>::infinity();
  for (auto& [id, obs] : by_id) {
    std::stable_sort(obs.begin(), obs.end(),
                     [](const Observation& a, const Observation& b) { return a.frame < b.frame; });
    for (std::size_t k = 1; k < obs.size(); ++k) {
      const double d = obs[k].frame - obs[k - 1].frame;
      if (d > 0.0) step = std::min(step, d);
    }
  }
  std::vector<TrackSegment> segments;
  for (auto& [id, obs] : by_id) {
    TrackSegment seg;
    seg.id = id;
    double last_frame = 0.0;
    for (std::size_t k = 0; k < obs.size(); ++k) {
      const Observation& o = obs[k];
      if (!seg.times.empty() && o.frame == last_frame) {
        ++report.dropped_duplicates;
        note(report, path + ":" + std::to_string(o.line) + ": person " + id + ": frame " +
                         fmt(o.frame) + " again; the first observation is kept");
        continue;
      }
      if (!seg.times.empty() && o.frame - last_frame > options.max_gap_steps * step) {
        ++report.reappearances;
        note(report, path + ":" + std::to_string(o.line) + ": person " + id + " reappears after " +
                         fmt((o.frame - last_frame) / options.fps) + " s: a new track");
        const int part = seg.part + 1;
        segments.push_back(std::move(seg));
        seg = TrackSegment();
        seg.id = id;
        seg.part = part;
      }
      seg.times.push_back(o.frame / options.fps);
      seg.points.push_back(o.p);
      last_frame = o.frame;
    }
    segments.push_back(std::move(seg));
  }
  return segments;
}

std::pair<double, double> trackTimeSpan(const std::vector<TrackSegment>& segments) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& s : segments) {
    if (s.times.empty()) continue;
    lo = std::min(lo, s.times.front());
    hi = std::max(hi, s.times.back());
  }
  return lo <= hi ? std::make_pair(lo, hi) : std::make_pair(0.0, 0.0);
}

std::vector<Obstacle> tracksInWindow(const std::vector<TrackSegment>& segments, double t0,
                                     double t1, double radius, TrackReport& report) {
  std::vector<Obstacle> out;
  for (const auto& seg : segments) {
    const auto& T = seg.times;
    std::vector<double> times;
    std::vector<Vec3> points;
    auto at = [&](double t) {  // linear between samples
      const auto it = std::upper_bound(T.begin(), T.end(), t);
      const std::size_t k = static_cast<std::size_t>(it - T.begin());
      if (k == 0) return seg.points.front();
      if (k >= T.size()) return seg.points.back();
      const double a = (t - T[k - 1]) / (T[k] - T[k - 1]);
      return Eigen::Vector2d((1 - a) * seg.points[k - 1] + a * seg.points[k]);
    };
    auto push = [&](double t, const Eigen::Vector2d& p) {
      if (!times.empty() && !(std::round((t - t0) * 1e9) / 1e9 > times.back())) return;
      // Rounded to 1 ns so that frame / fps - t0 does not write 0.3999999999999986 for 0.4.
      times.push_back(std::round((t - t0) * 1e9) / 1e9);
      points.emplace_back(p.x(), p.y(), 0.0);
    };
    if (!T.empty() && T.front() < t0 && T.back() > t0) push(t0, at(t0));
    for (std::size_t k = 0; k < T.size(); ++k) {
      if (T[k] >= t0 && T[k] <= t1) push(T[k], seg.points[k]);
    }
    if (!T.empty() && T.front() < t1 && T.back() > t1) push(t1, at(t1));
    const std::string name =
        "person_" + seg.id + (seg.part > 0 ? "_" + std::to_string(seg.part) : std::string());
    if (times.size() < 2) {
      ++report.outside_window;
      continue;
    }
    Obstacle o;
    o.name.clear();
    for (const char ch : name) {  // names are [A-Za-z0-9_-]+
      const bool ok = std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-';
      o.name += ok ? ch : '_';
    }
    o.shape.kind = ShapeKind::Circle;
    o.shape.radius = radius;
    o.center = points.front();
    o.motion.kind = MotionKind::Track;
    o.motion.times = std::move(times);
    o.motion.points = std::move(points);
    o.motion.present_from = o.motion.times.front();
    o.motion.present_until = o.motion.times.back();
    out.push_back(std::move(o));
  }
  report.imported = out.size();
  return out;
}

std::vector<TrackSegment> denserTracks(const std::vector<TrackSegment>& segments, int copies) {
  if (copies < 1 || copies > kMaxTrackCopies) {
    throw std::invalid_argument("copies must be in [1, " + std::to_string(kMaxTrackCopies) +
                                "], got " + std::to_string(copies));
  }
  std::size_t samples = 0;
  for (const auto& seg : segments) samples += seg.times.size();
  if (samples * static_cast<std::size_t>(copies) > kMaxTrackObservations) {
    throw std::invalid_argument("copies: more than " + std::to_string(kMaxTrackObservations) +
                                " samples in all");
  }
  const auto [first, last] = trackTimeSpan(segments);
  const double span = last - first;
  std::vector<TrackSegment> out = segments;
  if (!(span > 0.0)) return out;
  for (int c = 1; c < copies; ++c) {
    const double shift = span * c / copies;
    for (const auto& seg : segments) {
      TrackSegment before, after;  // before and after the wrap
      before.id = seg.id + "_c" + std::to_string(c);
      after.id = before.id + "w";
      before.part = after.part = seg.part;
      for (std::size_t k = 0; k < seg.times.size(); ++k) {
        const double t = seg.times[k] + shift;
        TrackSegment& piece = t <= last ? before : after;
        piece.times.push_back(t <= last ? t : t - span);
        piece.points.push_back(seg.points[k]);
      }
      for (auto* piece : {&before, &after}) {
        if (piece->times.size() >= 2) out.push_back(std::move(*piece));
      }
    }
  }
  return out;
}

std::vector<Scene> trackWindows(const Scene& scene, double length, double step) {
  if (!std::isfinite(length) || !(length > 0.0) || !std::isfinite(step) || !(step > 0.0)) {
    throw std::invalid_argument("track windows: length and step must be finite and > 0");
  }
  std::vector<TrackSegment> segments;
  std::vector<std::size_t> kept;  // obstacles that are not tracks
  for (std::size_t i = 0; i < scene.obstacles.size(); ++i) {
    const Obstacle& o = scene.obstacles[i];
    if (o.motion.kind != MotionKind::Track) {
      kept.push_back(i);
      continue;
    }
    TrackSegment seg;
    seg.id = o.name;
    seg.times = o.motion.times;
    for (const Vec3& p : o.motion.points) seg.points.push_back(p.head<2>());
    segments.push_back(std::move(seg));
  }
  const auto [first, last] = trackTimeSpan(segments);
  if (segments.empty() || last - first < length) return {scene};
  const double windows = std::floor((last - first - length) / step + 1e-9) + 1.0;
  if (windows > 10000.0) throw std::invalid_argument("track windows: more than 10000 windows");
  // Radius per segment, by position among the track obstacles.
  std::vector<double> radius;
  for (const Obstacle& o : scene.obstacles)
    if (o.motion.kind == MotionKind::Track) radius.push_back(o.shape.radius);
  std::vector<Scene> out;
  const double dt = scene.horizon.dt;
  for (int k = 0; k < static_cast<int>(windows); ++k) {
    const double t0 = first + k * step, t1 = t0 + length;
    Scene w = scene;
    char suffix[16];
    std::snprintf(suffix, sizeof suffix, "_w%03d", k);
    w.name = scene.name + suffix;
    w.obstacles.clear();
    for (const std::size_t i : kept) w.obstacles.push_back(scene.obstacles[i]);
    TrackReport report;
    for (std::size_t g = 0; g < segments.size(); ++g) {
      auto cut = tracksInWindow({segments[g]}, t0, t1, radius[g], report);
      for (auto& o : cut) {
        o.name = segments[g].id;  // keep the scene's names
        w.obstacles.push_back(std::move(o));
      }
    }
    if (dt > 0.0) w.horizon.duration = std::max(1.0, std::floor(length / dt + 1e-9)) * dt;
    out.push_back(std::move(w));
  }
  return out;
}

std::string trackWindowFamily(const std::string& name) {
  const std::size_t cut = name.rfind("_w");
  if (cut == std::string::npos || cut == 0 || cut + 2 >= name.size()) return "";
  for (std::size_t k = cut + 2; k < name.size(); ++k)
    if (!std::isdigit(static_cast<unsigned char>(name[k]))) return "";
  return name.substr(0, cut);
}

}  // namespace posh::scene
