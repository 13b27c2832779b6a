// Animated SVG and per-step stills of an online episode.
//
// The animation uses SMIL only (no script): every animated element runs with the same duration,
// begins at 0 and repeats indefinitely, so the whole picture loops in step.
//  - Per-step layers (graph edges, best paths, step counter, homotopy marker) are groups hidden
//    by default and made visible over their step's window by a discrete visibility <animate>.
//  - Moving obstacles and the robot are translated by a linear <animateTransform> through
//    keyframes (several per step for obstacles, the executed samples for the robot).
//  - The travelled path is one polyline revealed by animating its stroke-dashoffset with the
//    arc length travelled; samples in collision are dots that appear at their time.
// Pixel coordinates are rounded to 0.1 px to keep files small.
#include "posh/viz/EpisodeAnimation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "posh/viz/MapDrawing.h"
#include "posh/viz/SceneDrawing.h"

namespace posh::viz {

using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

// ---- colours and sizes ----------------------------------------------------------------------
constexpr const char* kGraphColour = "#3b7dd8";
constexpr const char* kPlanColour = "#d62728";
constexpr const char* kPreviousColour = "#111111";
constexpr const char* kTravelColour = "#2ca02c";
constexpr const char* kCollisionColour = "#e00000";
constexpr const char* kSwitchColour = "#b0179e";
constexpr const char* kFallbackColour = "#e07b00";  // the step rule's fallback (brake / evade)
constexpr const char* kRescueColour = "#138d90";    // a search rescue (docs/design.md §4.3)
constexpr const char* kMovingStyle = "fill=\"#e8b06a\" stroke=\"#8a5a1c\" stroke-width=\"1\"";
constexpr const char* kStaticStyle = "fill=\"#8c8c8c\" stroke=\"#444\" stroke-width=\"1\"";
constexpr const char* kRobotStyle = "fill=\"#d0d0d0\" stroke=\"#222\" stroke-width=\"1.5\"";
constexpr double kMarginPx = 20.0;
constexpr double kHeaderPx = 46.0;  // title and step counter above the workspace
constexpr double kLegendPx = 50.0;  // two legend rows below the workspace
constexpr long kTicks = 100000;     // keyTimes resolution (fractions of the loop)

// ---- number formatting ----------------------------------------------------------------------

// Appends x rounded to 0.1, without a trailing ".0".
void appendNum(std::string& out, double x) {
  long v = std::lround(x * 10.0);
  if (v < 0) {
    out += '-';
    v = -v;
  }
  out += std::to_string(v / 10);
  if (v % 10 != 0) {
    out += '.';
    out += static_cast<char>('0' + v % 10);
  }
}

std::string num(double x) {
  std::string s;
  appendNum(s, x);
  return s;
}

std::string fixed(double x, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, x);
  return buf;
}

// A keyTimes entry for tick / kTicks.
std::string fraction(long tick) {
  if (tick <= 0) return "0";
  if (tick >= kTicks) return "1";
  char buf[16];
  std::snprintf(buf, sizeof buf, "0.%05ld", tick);
  std::string s = buf;
  while (s.back() == '0') s.pop_back();
  return s;
}

// ---- animation timing -----------------------------------------------------------------------

// Maps scene time to playback time: step k plays over [k, k + 1) * seconds_per_step, then the
// final state is held for `hold` seconds before the loop restarts.
class Timeline {
 public:
  Timeline(std::vector<double> step_times, double end_time, double seconds_per_step, double hold)
      : times_(std::move(step_times)), sps_(seconds_per_step) {
    times_.push_back(std::max(end_time, times_.empty() ? 0.0 : times_.back()));
    end_ = sps_ * static_cast<double>(times_.size() - 1);
    total_ = std::max(end_ + hold, 1e-3);
  }

  std::size_t steps() const { return times_.size() - 1; }
  double stepTime(std::size_t k) const { return times_[k]; }
  double endTime() const { return times_.back(); }
  double total() const { return total_; }
  double playbackOfStep(std::size_t k) const { return sps_ * static_cast<double>(k); }
  double playbackEnd() const { return end_; }

  double playback(double t) const {
    if (steps() == 0 || t <= times_.front()) return 0.0;
    if (t >= times_.back()) return end_;
    const auto it = std::upper_bound(times_.begin(), times_.end(), t);
    const std::size_t k = static_cast<std::size_t>(it - times_.begin()) - 1;
    const double span = times_[k + 1] - times_[k];
    const double s = span > 0 ? (t - times_[k]) / span : 0.0;
    return sps_ * (static_cast<double>(k) + s);
  }

  long tick(double playback_seconds) const {
    return std::clamp(std::lround(playback_seconds / total_ * kTicks), 0L, kTicks);
  }
  std::string dur() const { return fixed(total_, 3) + "s"; }

 private:
  std::vector<double> times_;
  double sps_, end_ = 0.0, total_ = 1.0;
};

// Discrete visibility over playback window [a, b) ticks; "" if always visible.
std::string visibilityAnimation(const Timeline& tl, long a, long b) {
  std::string values, keys;
  if (a <= 0 && b >= kTicks) return "";
  if (a <= 0) {
    values = "visible;hidden";
    keys = "0;" + fraction(b);
  } else if (b >= kTicks) {
    values = "hidden;visible";
    keys = "0;" + fraction(a);
  } else {
    values = "hidden;visible;hidden";
    keys = "0;" + fraction(a) + ";" + fraction(b);
  }
  return "<animate attributeName=\"visibility\" calcMode=\"discrete\" dur=\"" + tl.dur() +
         "\" repeatCount=\"indefinite\" values=\"" + values + "\" keyTimes=\"" + keys + "\"/>";
}

// Keyframes of a linear animation; later keys falling on the same tick are dropped.
class Track {
 public:
  void add(long tick, const std::string& value) {
    if (!ticks_.empty() && tick <= ticks_.back()) return;
    if (ticks_.empty() && tick > 0) push(0, value);
    push(tick, value);
  }

  // <animateTransform type="translate"> or <animate attributeName=...>; "" when empty.
  std::string element(const Timeline& tl, const std::string& head) {
    if (ticks_.empty()) return "";
    if (ticks_.back() < kTicks) push(kTicks, last_);
    return head + " dur=\"" + tl.dur() + "\" repeatCount=\"indefinite\" values=\"" + values_ +
           "\" keyTimes=\"" + keys_ + "\"/>";
  }

 private:
  void push(long tick, const std::string& value) {
    if (!ticks_.empty()) {
      values_ += ';';
      keys_ += ';';
    }
    ticks_.push_back(tick);
    values_ += value;
    keys_ += fraction(tick);
    last_ = value;
  }
  std::vector<long> ticks_;
  std::string values_, keys_, last_;
};

// ---- the drawing ----------------------------------------------------------------------------

class EpisodePainter {
 public:
  EpisodePainter(const online::EpisodeResult& episode, const scene::DynamicScene& dyn,
                 const AnimationOptions& options)
      : ep_(episode),
        dyn_(dyn),
        sc_(dyn.scene()),
        opt_(options),
        geometry_(makeCanvasFor(dyn.scene(), options.width_px)),
        timeline_(stepTimes(episode, dyn.scene()), endTime(episode, dyn.scene()),
                  std::max(options.seconds_per_step, 1e-3), holdSeconds(options)) {
    ws_top_left_ = geometry_.toPixel({sc_.workspace.lower.x(), sc_.workspace.upper.y()});
    ws_bottom_right_ = geometry_.toPixel({sc_.workspace.upper.x(), sc_.workspace.lower.y()});
    for (const auto& p : ep_.executed) executed_px_.push_back(px(p));
  }

  static SvgCanvas makeCanvasFor(const scene::Scene& s, double width_px) {
    const Vector2d lower = s.workspace.lower.head<2>(), upper = s.workspace.upper.head<2>();
    const double scale = (width_px - 2.0 * kMarginPx) / std::max(upper.x() - lower.x(), 1e-9);
    return SvgCanvas(lower - Vector2d(0, kLegendPx / scale), upper + Vector2d(0, kHeaderPx / scale),
                     width_px, kMarginPx);
  }

  SvgCanvas canvas() const { return makeCanvasFor(sc_, opt_.width_px); }
  std::size_t steps() const { return timeline_.steps(); }

  std::string animation() const {
    SvgCanvas c = canvas();
    std::string out;
    out.reserve(1 << 20);
    out += staticLayer();
    out += animatedObstacles();
    for (std::size_t k = 0; k < steps(); ++k) {
      const long a = timeline_.tick(timeline_.playbackOfStep(k));
      const long b = timeline_.tick(timeline_.playbackOfStep(k + 1));
      out += "<g visibility=\"hidden\">" + visibilityAnimation(timeline_, a, b) + "\n";
      out += stepLayer(k);
      out += "</g>\n";
    }
    out += animatedTravel();
    out += animatedRobot();
    out += closeClip();
    out += header();
    // Step counters, then the homotopy labels (each kept up for a while, up to the next one).
    std::vector<std::size_t> switches;
    for (std::size_t k = 0; k < steps(); ++k) {
      const long a = timeline_.tick(timeline_.playbackOfStep(k));
      const long b = timeline_.tick(timeline_.playbackOfStep(k + 1));
      out += "<g visibility=\"hidden\">" + visibilityAnimation(timeline_, a, b);
      out += counter(k) + "</g>\n";
      if (k < ep_.steps.size() && ep_.steps[k].homotopy_switch) switches.push_back(k);
    }
    for (std::size_t i = 0; i < switches.size(); ++i) {
      const double from = timeline_.playbackOfStep(switches[i]);
      double to = std::max(timeline_.playbackOfStep(switches[i] + 1), from + kSwitchLinger);
      if (i + 1 < switches.size()) to = std::min(to, timeline_.playbackOfStep(switches[i + 1]));
      to = std::min(to, timeline_.playbackEnd());
      out += "<g visibility=\"hidden\">" +
             visibilityAnimation(timeline_, timeline_.tick(from), timeline_.tick(to));
      out += switchLabel(switches[i]) + "</g>\n";
    }
    // The held final state.
    out += "<g visibility=\"hidden\">" +
           visibilityAnimation(timeline_, timeline_.tick(timeline_.playbackEnd()), kTicks);
    out += endLabel() + "</g>\n";
    out += legend();
    c.raw(out);
    return c.str();
  }

  std::string frame(std::size_t k) const {
    SvgCanvas c = canvas();
    const double t = timeline_.stepTime(k);
    std::string out = staticLayer();
    for (std::size_t i = 0; i < sc_.obstacles.size(); ++i) {
      if (sc_.obstacles[i].isMoving() && dyn_.present(i, t)) out += obstacleShape(i, t);
    }
    out += stepLayer(k);
    // Travelled so far: the executed samples up to this step's start.
    const std::size_t last = lastSampleAt(t);
    if (last != kNone) {
      out += "<path d=\"" + pathData(executed_px_.begin(), executed_px_.begin() + last + 1) +
             "\" " + travelStyle() + "/>\n";
      for (std::size_t j = 0; j <= last; ++j) {
        if (inCollision(j)) out += collisionDot(executed_px_[j], "");
      }
    }
    const Vector2d robot = last != kNone ? executed_px_[last] : px(sc_.start);
    out += robotShape(robot);
    out += closeClip();
    out += header();
    out += counter(k);
    if (k < ep_.steps.size() && ep_.steps[k].homotopy_switch) out += switchLabel(k);
    out += legend();
    c.raw(out);
    return c.str();
  }

 private:
  static constexpr std::size_t kNone = static_cast<std::size_t>(-1);
  static constexpr double kSwitchLinger = 1.0;    // playback seconds a homotopy label stays up
  static constexpr double kStripWidthPx = 180.0;  // class-count strip in the title line
  static constexpr double kStripHeightPx = 14.0;

  static std::vector<double> stepTimes(const online::EpisodeResult& ep, const scene::Scene& s) {
    std::vector<double> times;
    for (const auto& st : ep.steps) times.push_back(st.time);
    if (times.empty() && !ep.executed_times.empty()) {
      // Not recorded: one step per horizon dt over the executed motion.
      const double dt = s.horizon.dt > 0 ? s.horizon.dt : 1.0;
      for (double t = 0.0; t < ep.executed_times.back() - 1e-9; t += dt) times.push_back(t);
    }
    return times;
  }
  static double endTime(const online::EpisodeResult& ep, const scene::Scene& s) {
    if (!ep.executed_times.empty()) return ep.executed_times.back();
    if (!ep.steps.empty()) return ep.steps.back().time + s.horizon.dt;
    return 0.0;
  }
  static double holdSeconds(const AnimationOptions& o) {
    return std::max(1.5, 6.0 * std::max(o.seconds_per_step, 1e-3));
  }

  Vector2d px(const Vector3d& p) const { return geometry_.toPixel(p.head<2>()); }
  Vector2d px(const Vector2d& p) const { return geometry_.toPixel(p); }
  double r_px(double metres) const { return geometry_.toPixels(metres); }

  static void appendPoint(std::string& out, const Vector2d& p) {
    appendNum(out, p.x());
    out += ',';
    appendNum(out, p.y());
  }

  // "Mx,y x,y ..." of pixel points, skipping repeats after rounding.
  template <class It>
  static std::string pathData(It begin, It end) {
    std::string d;
    long lx = 0, ly = 0;
    bool first = true;
    for (It it = begin; it != end; ++it) {
      const long rx = std::lround(it->x() * 10.0), ry = std::lround(it->y() * 10.0);
      if (!first && rx == lx && ry == ly) continue;
      d += first ? "M" : " ";
      appendPoint(d, *it);
      lx = rx;
      ly = ry;
      first = false;
    }
    return d;
  }
  std::string worldPathData(const std::vector<Vector3d>& pts) const {
    std::vector<Vector2d> p;
    p.reserve(pts.size());
    for (const auto& q : pts) p.push_back(px(q));
    return pathData(p.begin(), p.end());
  }

  std::string travelStyle() const {
    return std::string("fill=\"none\" stroke=\"") + kTravelColour +
           "\" stroke-width=\"2.5\" stroke-linejoin=\"round\" stroke-linecap=\"round\"";
  }

  bool inCollision(std::size_t j) const {
    return j < ep_.executed_in_collision.size() && ep_.executed_in_collision[j] != 0;
  }

  // Index of the last executed sample at or before scene time t (kNone if none).
  std::size_t lastSampleAt(double t) const {
    std::size_t last = kNone;
    for (std::size_t j = 0; j < executed_px_.size() && j < ep_.executed_times.size(); ++j) {
      if (ep_.executed_times[j] <= t + 1e-9) last = j;
    }
    return last;
  }

  std::string collisionDot(const Vector2d& p, const std::string& animation) const {
    const double r = std::max(2.0, r_px(0.25 * sc_.robot.radius));
    std::string s = "<circle cx=\"" + num(p.x()) + "\" cy=\"" + num(p.y()) + "\" r=\"" + num(r) +
                    "\" fill=\"" + kCollisionColour + "\" stroke=\"#600\" stroke-width=\"0.5\"";
    if (animation.empty()) return s + "/>\n";
    return s + " visibility=\"hidden\">" + animation + "</circle>\n";
  }

  std::string robotShape(const Vector2d& at) const {
    return "<circle cx=\"" + num(at.x()) + "\" cy=\"" + num(at.y()) + "\" r=\"" +
           num(r_px(sc_.robot.radius)) + "\" " + kRobotStyle + "/>\n";
  }

  // Obstacle i at its true pose at time t.
  std::string obstacleShape(std::size_t i, double t) const {
    const auto& o = sc_.obstacles[i];
    const Footprint f = footprint(o, dyn_.pose(i, t));
    const char* style = o.isMoving() ? kMovingStyle : kStaticStyle;
    if (f.is_disc) {
      const Vector2d c = px(f.center);
      return "<circle cx=\"" + num(c.x()) + "\" cy=\"" + num(c.y()) + "\" r=\"" +
             num(r_px(f.radius)) + "\" " + style + "/>\n";
    }
    std::string s = "<polygon points=\"";
    for (std::size_t v = 0; v < f.polygon.size(); ++v) {
      if (v) s += ' ';
      appendPoint(s, px(f.polygon[v]));
    }
    return s + "\" " + style + "/>\n";
  }

  std::string staticLayer() const {
    std::string out;
    out += workspaceRect("fill=\"#fbfbf8\" stroke=\"none\"") + "\n";
    out += openClip();  // closed after the robot
    if (sc_.map) out += mapMarkup(*sc_.map, geometry_);
    for (std::size_t i = 0; i < sc_.obstacles.size(); ++i) {
      if (!sc_.obstacles[i].isMoving()) out += obstacleShape(i, 0.0);
    }
    const Vector2d g = px(sc_.goal), s = px(sc_.start);
    const double r = r_px(sc_.robot.radius);
    out += "<circle cx=\"" + num(g.x()) + "\" cy=\"" + num(g.y()) + "\" r=\"" + num(r) +
           "\" fill=\"#6cc36c\" stroke=\"#2a7a2a\" stroke-width=\"1.2\"/>\n";
    out += "<circle cx=\"" + num(s.x()) + "\" cy=\"" + num(s.y()) + "\" r=\"" + num(r) +
           "\" fill=\"none\" stroke=\"#777\" stroke-width=\"1\" stroke-dasharray=\"3,2\"/>\n";
    const std::string font = "font-family=\"sans-serif\" font-size=\"11\" fill=\"#333\"";
    out += "<text x=\"" + num(g.x() + r + 3) + "\" y=\"" + num(g.y() + 4) + "\" " + font +
           ">goal</text>\n";
    out += "<text x=\"" + num(s.x() + r + 3) + "\" y=\"" + num(s.y() + 4) + "\" " + font +
           ">start</text>\n";
    return out;
  }

  // Dynamic layers are clipped to the workspace: moving obstacles reflect off the bounds by
  // their reference point and may stick out, and so may the planners' paths.
  std::string openClip() const {
    return "<defs><clipPath id=\"workspace\">" + workspaceRect("") +
           "</clipPath></defs>\n<g clip-path=\"url(#workspace)\">\n";
  }

  std::string workspaceRect(const std::string& style) const {
    return "<rect x=\"" + num(ws_top_left_.x()) + "\" y=\"" + num(ws_top_left_.y()) +
           "\" width=\"" + num(ws_bottom_right_.x() - ws_top_left_.x()) + "\" height=\"" +
           num(ws_bottom_right_.y() - ws_top_left_.y()) + "\" " + style + "/>";
  }
  // Ends the clipped group and redraws the workspace border over it.
  std::string closeClip() const {
    return "</g>\n" + workspaceRect("fill=\"none\" stroke=\"#333\" stroke-width=\"1.5\"") + "\n";
  }

  // Moving obstacles drawn at t = 0 and translated through keyframes.
  std::string animatedObstacles() const {
    const int per_step = std::max(1, opt_.keyframes_per_step);
    std::string out;
    for (std::size_t i = 0; i < sc_.obstacles.size(); ++i) {
      if (!sc_.obstacles[i].isMoving()) continue;
      const Vector2d origin = px(dyn_.position(i, timeline_.stepTime(0)));
      Track track;
      auto key = [&](double t) {
        const Vector2d d = px(dyn_.position(i, t)) - origin;
        track.add(timeline_.tick(timeline_.playback(t)), num(d.x()) + ' ' + num(d.y()));
      };
      for (std::size_t k = 0; k < steps(); ++k) {
        const double t0 = timeline_.stepTime(k), t1 = timeline_.stepTime(k + 1);
        for (int j = 0; j < per_step; ++j) key(t0 + (t1 - t0) * j / per_step);
      }
      key(timeline_.endTime());
      // A presence interval (recorded tracks): shown only while the obstacle exists.
      const auto& motion = sc_.obstacles[i].motion;
      if (motion.present_from > timeline_.endTime() ||
          motion.present_until < timeline_.stepTime(0)) {
        continue;
      }
      const long from = motion.present_from <= timeline_.stepTime(0)
                            ? 0
                            : timeline_.tick(timeline_.playback(motion.present_from));
      const long until = motion.present_until >= timeline_.endTime()
                             ? kTicks
                             : timeline_.tick(timeline_.playback(motion.present_until));
      const std::string presence = visibilityAnimation(timeline_, from, until);
      out += (presence.empty() ? "<g>" : "<g visibility=\"hidden\">" + presence) +
             track.element(timeline_,
                           "<animateTransform attributeName=\"transform\" type=\"translate\"") +
             "\n" + obstacleShape(i, timeline_.stepTime(0)) + "</g>\n";
    }
    return out;
  }

  // Graph edges, previous and current best paths, and the switch ring of step k.
  std::string stepLayer(std::size_t k) const {
    if (k >= ep_.steps.size()) return "";
    const online::StepRecord& st = ep_.steps[k];
    std::string out;
    if (!st.graph_edges.empty()) {
      std::string d;
      for (const auto& e : st.graph_edges) {
        if (e.size() < 2) continue;
        if (!d.empty()) d += ' ';
        d += worldPathData(e);
      }
      out += "<path d=\"" + d + "\" fill=\"none\" stroke=\"" + kGraphColour +
             "\" stroke-width=\"0.8\" stroke-opacity=\"0.75\"/>\n";
    }
    if (k > 0 && ep_.steps[k - 1].plan.size() >= 2) {
      out += "<path d=\"" + worldPathData(ep_.steps[k - 1].plan) + "\" fill=\"none\" stroke=\"" +
             kPreviousColour + "\" stroke-width=\"1.2\" stroke-opacity=\"0.85\"/>\n";
    }
    if (st.plan.size() >= 2) {
      out += "<path d=\"" + worldPathData(st.plan) + "\" fill=\"none\" stroke=\"" + kPlanColour +
             "\" stroke-width=\"2.4\" stroke-linejoin=\"round\"" +
             (st.plan_feasible ? "" : " stroke-dasharray=\"6,4\"") + "/>\n";
    }
    if (st.fallback) {
      // A square around the robot: this step executed the fallback, not the (dashed) plan.
      const Vector2d m = px(st.measured);
      const double h = r_px(sc_.robot.radius) + 4;
      out += "<rect x=\"" + num(m.x() - h) + "\" y=\"" + num(m.y() - h) + "\" width=\"" +
             num(2 * h) + "\" height=\"" + num(2 * h) + "\" fill=\"none\" stroke=\"" +
             kFallbackColour + "\" stroke-width=\"2.5\"/>\n";
    }
    if (st.rescued) {
      // A diamond around the robot: this step's plan is the space-time search's way.
      const Vector2d m = px(st.measured);
      const double h = r_px(sc_.robot.radius) + 6;
      out += "<path d=\"M" + num(m.x()) + ',' + num(m.y() - h) + " L" + num(m.x() + h) + ',' +
             num(m.y()) + " L" + num(m.x()) + ',' + num(m.y() + h) + " L" + num(m.x() - h) + ',' +
             num(m.y()) + " Z\" fill=\"none\" stroke=\"" + kRescueColour +
             "\" stroke-width=\"2.5\"/>\n";
    }
    if (st.homotopy_switch) {
      const Vector2d m = px(st.measured);
      out += "<circle cx=\"" + num(m.x()) + "\" cy=\"" + num(m.y()) + "\" r=\"" +
             num(r_px(sc_.robot.radius) + 7) + "\" fill=\"none\" stroke=\"" + kSwitchColour +
             "\" stroke-width=\"2.5\" stroke-dasharray=\"5,3\"/>\n";
    }
    return out;
  }

  std::string animatedTravel() const {
    if (executed_px_.size() < 2) return "";
    std::vector<double> cumulative(executed_px_.size(), 0.0);
    // Arc length of the rounded points, as the browser will measure them.
    auto rounded = [](const Vector2d& p) {
      return Vector2d(std::lround(p.x() * 10.0) / 10.0, std::lround(p.y() * 10.0) / 10.0);
    };
    for (std::size_t j = 1; j < executed_px_.size(); ++j) {
      cumulative[j] =
          cumulative[j - 1] + (rounded(executed_px_[j]) - rounded(executed_px_[j - 1])).norm();
    }
    const double dash = cumulative.back() + 2.0;
    Track track;
    for (std::size_t j = 0; j < executed_px_.size() && j < ep_.executed_times.size(); ++j) {
      track.add(timeline_.tick(timeline_.playback(ep_.executed_times[j])),
                num(dash - cumulative[j]));
    }
    std::string out = "<path d=\"" + pathData(executed_px_.begin(), executed_px_.end()) + "\" " +
                      travelStyle() + " stroke-dasharray=\"" + num(dash) + ' ' + num(dash) +
                      "\" stroke-dashoffset=\"" + num(dash) + "\">" +
                      track.element(timeline_, "<animate attributeName=\"stroke-dashoffset\"") +
                      "</path>\n";
    for (std::size_t j = 0; j < executed_px_.size() && j < ep_.executed_times.size(); ++j) {
      if (!inCollision(j)) continue;
      const long a = timeline_.tick(timeline_.playback(ep_.executed_times[j]));
      out += collisionDot(executed_px_[j], visibilityAnimation(timeline_, a, kTicks));
    }
    return out;
  }

  std::string animatedRobot() const {
    if (executed_px_.empty()) return robotShape(px(sc_.start));
    Track track;
    for (std::size_t j = 0; j < executed_px_.size() && j < ep_.executed_times.size(); ++j) {
      track.add(timeline_.tick(timeline_.playback(ep_.executed_times[j])),
                num(executed_px_[j].x()) + ' ' + num(executed_px_[j].y()));
    }
    return "<g>" +
           track.element(timeline_,
                         "<animateTransform attributeName=\"transform\" type=\"translate\"") +
           "\n" + robotShape(Vector2d::Zero()) + "</g>\n";
  }

  double headerY(int line) const { return ws_top_left_.y() - kHeaderPx + 16.0 + 20.0 * line; }

  std::string header() const {
    std::string out = classStrip();
    if (opt_.title.empty()) return out;
    return out + "<text x=\"" + num(ws_top_left_.x()) + "\" y=\"" + num(headerY(0)) +
           "\" font-family=\"sans-serif\" font-size=\"15\" font-weight=\"bold\" fill=\"#222\">" +
           escapeXml(opt_.title) + "</text>\n";
  }

  // The graph planners' homotopy class count per step (StepRecord::classes) as a strip of bars
  // at the right of the title line; counter() marks the current step's bar. Empty when no step
  // has a count (3D, sampling planners).
  int maxClasses() const {
    int most = 0;
    for (const auto& st : ep_.steps) most = std::max(most, st.classes);
    return most;
  }
  double stripBarWidth() const { return kStripWidthPx / std::max<std::size_t>(steps(), 1); }
  double stripLeft() const { return ws_bottom_right_.x() - kStripWidthPx; }
  double stripBottom() const { return headerY(0) + 2.0; }
  std::string classStrip() const {
    const int most = maxClasses();
    if (most <= 0) return "";
    std::string out = "<g fill=\"" + std::string(kGraphColour) + "\">\n";
    const double w = stripBarWidth();
    for (std::size_t k = 0; k < ep_.steps.size() && k < steps(); ++k) {
      const int c = ep_.steps[k].classes;
      if (c <= 0) continue;
      const double h = kStripHeightPx * c / most;
      out += "<rect x=\"" + num(stripLeft() + w * static_cast<double>(k)) + "\" y=\"" +
             num(stripBottom() - h) + "\" width=\"" + num(std::max(w - 0.4, 0.4)) + "\" height=\"" +
             num(h) + "\"/>\n";
    }
    out += "</g>\n<text x=\"" + num(stripLeft() - 6.0) + "\" y=\"" + num(stripBottom()) +
           "\" text-anchor=\"end\" font-family=\"sans-serif\" font-size=\"11\" fill=\"#444\">"
           "homotopy classes per step (max " +
           std::to_string(most) + ")</text>\n";
    return out;
  }
  std::string classMarker(std::size_t k) const {
    if (maxClasses() <= 0 || k >= ep_.steps.size()) return "";
    const double w = stripBarWidth();
    return "<rect x=\"" + num(stripLeft() + w * static_cast<double>(k) - 0.5) + "\" y=\"" +
           num(stripBottom() - kStripHeightPx - 1.5) + "\" width=\"" + num(w + 0.6) +
           "\" height=\"" + num(kStripHeightPx + 3.0) + "\" fill=\"none\" stroke=\"" + kPlanColour +
           "\" stroke-width=\"1.2\"/>\n";
  }

  std::string counter(std::size_t k) const {
    int switches = 0;
    for (std::size_t j = 0; j <= k && j < ep_.steps.size(); ++j)
      switches += ep_.steps[j].homotopy_switch;
    std::string s = "step " + std::to_string(k + 1) + " / " + std::to_string(steps()) +
                    ", t = " + fixed(timeline_.stepTime(k), 2) + " s";
    std::string extra;
    if (k < ep_.steps.size()) {
      extra = "switches: " + std::to_string(switches);
      if (ep_.steps[k].classes >= 0) extra += ", classes: " + std::to_string(ep_.steps[k].classes);
      if (!ep_.steps[k].plan_feasible) extra += ", plan infeasible";
      if (ep_.steps[k].fallback) extra += ", fallback";
      if (ep_.steps[k].rescued) extra += ", search rescue";
    }
    return classMarker(k) + "<text x=\"" + num(ws_top_left_.x()) + "\" y=\"" + num(headerY(1)) +
           "\" font-family=\"sans-serif\" font-size=\"14\" fill=\"#222\">" + s +
           (extra.empty() ? ""
                          : "<tspan fill=\"#666\" font-size=\"12\">   (" + extra + ")</tspan>") +
           "</text>\n";
  }

  std::string switchLabel(std::size_t k) const {
    return "<text x=\"" + num(ws_bottom_right_.x()) + "\" y=\"" + num(headerY(1)) +
           "\" text-anchor=\"end\" font-family=\"sans-serif\" font-size=\"15\" "
           "font-weight=\"bold\" fill=\"" +
           kSwitchColour + "\">homotopy switch (step " + std::to_string(k + 1) + ")</text>\n";
  }

  std::string endLabel() const {
    const auto& m = ep_.metrics;
    std::string s =
        "end, t = " + fixed(timeline_.endTime(), 2) +
        " s: " + (m.success ? "success" : (m.reached_goal ? "goal reached" : "goal not reached"));
    if (m.collided) s += ", collided (" + fixed(m.collision_intensity, 1) + " % of samples)";
    s += ", homotopy switches: " + std::to_string(m.homotopy_switches);
    if (m.fallback_steps > 0) s += ", fallback steps: " + std::to_string(m.fallback_steps);
    if (m.rescue_steps > 0) s += ", search rescues: " + std::to_string(m.rescue_steps);
    return "<text x=\"" + num(ws_top_left_.x()) + "\" y=\"" + num(headerY(1)) +
           "\" font-family=\"sans-serif\" font-size=\"14\" fill=\"#222\">" + escapeXml(s) +
           "</text>\n";
  }

  std::string legend() const {
    struct Item {
      std::string label, symbol;
    };
    auto line = [](const char* colour, double width, const char* extra) {
      return std::string("<line x1=\"0\" y1=\"0\" x2=\"22\" y2=\"0\" stroke=\"") + colour +
             "\" stroke-width=\"" + num(width) + "\"" + extra + "/>";
    };
    auto disc = [](const char* style) {
      return std::string("<circle cx=\"11\" cy=\"0\" r=\"6\" ") + style + "/>";
    };
    const std::vector<Item> items = {
        {"graph edges", line(kGraphColour, 1.0, "")},
        {"best path", line(kPlanColour, 2.4, "")},
        {"previous best", line(kPreviousColour, 1.2, "")},
        {"travelled", line(kTravelColour, 2.5, "")},
        {"collision",
         std::string("<circle cx=\"11\" cy=\"0\" r=\"3\" fill=\"") + kCollisionColour + "\"/>"},
        {"robot", disc(kRobotStyle)},
        {"goal", disc("fill=\"#6cc36c\" stroke=\"#2a7a2a\"")},
        {"moving obstacle", disc(kMovingStyle)},
        {"static obstacle", disc(kStaticStyle)},
        {"homotopy switch", std::string("<circle cx=\"11\" cy=\"0\" r=\"6\" fill=\"none\" "
                                        "stroke=\"") +
                                kSwitchColour + "\" stroke-width=\"2\" stroke-dasharray=\"3,2\"/>"},
        {"fallback step", std::string("<rect x=\"5\" y=\"-6\" width=\"12\" height=\"12\" "
                                      "fill=\"none\" stroke=\"") +
                              kFallbackColour + "\" stroke-width=\"2\"/>"},
        {"search rescue", std::string("<path d=\"M11,-7 L18,0 L11,7 L4,0 Z\" fill=\"none\" "
                                      "stroke=\"") +
                              kRescueColour + "\" stroke-width=\"2\"/>"},
    };
    const double left = ws_top_left_.x(), width = ws_bottom_right_.x() - left;
    const int per_row = 6;
    const double column = width / per_row;
    std::string out = "<g font-family=\"sans-serif\" font-size=\"12\" fill=\"#222\">\n";
    for (std::size_t i = 0; i < items.size(); ++i) {
      const double x = left + column * static_cast<double>(i % per_row);
      const double y = ws_bottom_right_.y() + 18.0 + 20.0 * static_cast<double>(i / per_row);
      out += "<g transform=\"translate(" + num(x) + ',' + num(y) + ")\">" + items[i].symbol +
             "<text x=\"28\" y=\"4\">" + items[i].label + "</text></g>\n";
    }
    return out + "</g>\n";
  }

  const online::EpisodeResult& ep_;
  const scene::DynamicScene& dyn_;
  const scene::Scene& sc_;
  AnimationOptions opt_;
  SvgCanvas geometry_;  // pixel mapping only
  Timeline timeline_;
  Vector2d ws_top_left_, ws_bottom_right_;
  std::vector<Vector2d> executed_px_;
};

}  // namespace

std::string episodeAnimation(const online::EpisodeResult& episode, const scene::DynamicScene& dyn,
                             const AnimationOptions& options) {
  return EpisodePainter(episode, dyn, options).animation();
}

int writeEpisodeFrames(const online::EpisodeResult& episode, const scene::DynamicScene& dyn,
                       const std::string& directory, const AnimationOptions& options) {
  std::error_code ec;
  std::filesystem::create_directories(directory, ec);
  if (ec || !std::filesystem::is_directory(directory)) {
    throw std::runtime_error("cannot create directory " + directory);
  }
  const EpisodePainter painter(episode, dyn, options);
  const std::size_t n = std::min(painter.steps(), episode.steps.size());
  for (std::size_t k = 0; k < n; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "/step_%03zu.svg", k);
    const std::string svg = painter.frame(k);
    const std::string path = directory + name;
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) throw std::runtime_error("cannot write " + path);
    const bool ok = std::fwrite(svg.data(), 1, svg.size(), f) == svg.size();
    if (std::fclose(f) != 0 || !ok) throw std::runtime_error("error writing " + path);
  }
  return static_cast<int>(n);
}

}  // namespace posh::viz
