#include "posh/viz/BenchPlots.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "posh/bench/Report.h"
#include "posh/viz/SvgCanvas.h"

namespace posh::viz {

namespace {

namespace fs = std::filesystem;

const char* kFont = "DejaVu Sans, Helvetica, Arial, sans-serif";

std::string fixed(double v, int digits) {
  if (!std::isfinite(v)) return "-";
  if (std::fabs(v) < 0.5 * std::pow(10.0, -digits)) v = 0.0;  // no "-0.0"
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, v);
  return buffer;
}

/// Characters (not bytes) of UTF-8 text, for estimating its width.
std::size_t utf8Length(const std::string& s) {
  return static_cast<std::size_t>(std::count_if(
      s.begin(), s.end(), [](char c) { return (static_cast<unsigned char>(c) & 0xC0) != 0x80; }));
}

std::string px(double v) {
  return fixed(v, 1);
}

/// Digits the Markdown report shows for the metric.
int metricDigits(BenchMetric metric) {
  return metric == BenchMetric::CollisionIntensity ? 2 : 1;
}

double barValue(const bench::Aggregate& a, BenchMetric metric) {
  switch (metric) {
    case BenchMetric::SuccessRate:
      return 100.0 * a.success_rate;
    case BenchMetric::CollisionIntensity:
      return a.collision_intensity;
    case BenchMetric::TimeStep:
      return a.time_step_ms;
    case BenchMetric::TimeFirst:
      return a.time_first_ms;
  }
  return 0.0;
}

std::string metricNote(BenchMetric metric) {
  switch (metric) {
    case BenchMetric::SuccessRate:
      return "runs that reached the goal without a collision";
    case BenchMetric::CollisionIntensity:
      return "% of executed samples in collision, mean over the runs that collided (0 if none)";
    case BenchMetric::TimeStep:
      return "bar: median over all planner calls at t > 0; whisker: 95th percentile";
    case BenchMetric::TimeFirst:
      return "mean of the planner call at t = 0";
  }
  return "";
}

std::string metricTitle(BenchMetric metric) {
  switch (metric) {
    case BenchMetric::SuccessRate:
      return "Success rate";
    case BenchMetric::CollisionIntensity:
      return "Collision intensity";
    case BenchMetric::TimeStep:
      return "Computation time per step (t > 0)";
    case BenchMetric::TimeFirst:
      return "Computation time at t = 0";
  }
  return "";
}

struct Rgb {
  int r, g, b;
};

/// Okabe-Ito's colour-blind-safe colours (light yellow last), then hues by the golden angle.
Rgb plannerColour(std::size_t i) {
  static const Rgb kColours[] = {{0x00, 0x72, 0xB2}, {0xE6, 0x9F, 0x00}, {0x00, 0x9E, 0x73},
                                 {0xD5, 0x5E, 0x00}, {0xCC, 0x79, 0xA7}, {0x56, 0xB4, 0xE9},
                                 {0x44, 0x44, 0x44}, {0xF0, 0xE4, 0x42}};
  const std::size_t n = sizeof(kColours) / sizeof(kColours[0]);
  if (i < n) return kColours[i];
  // HSV with s = 0.65, v = 0.8.
  const double h = std::fmod(static_cast<double>(i - n) * 137.508 + 20.0, 360.0) / 60.0;
  const double v = 0.8, c = v * 0.65, x = c * (1.0 - std::fabs(std::fmod(h, 2.0) - 1.0));
  double r = 0, g = 0, b = 0;
  switch (static_cast<int>(h)) {
    case 0:
      r = c, g = x;
      break;
    case 1:
      r = x, g = c;
      break;
    case 2:
      g = c, b = x;
      break;
    case 3:
      g = x, b = c;
      break;
    case 4:
      r = x, b = c;
      break;
    default:
      r = c, b = x;
  }
  const double m = v - c;
  auto channel = [m](double u) { return static_cast<int>(std::lround(255.0 * (u + m))); };
  return {channel(r), channel(g), channel(b)};
}

std::string hex(const Rgb& c) {
  char buffer[8];
  std::snprintf(buffer, sizeof buffer, "#%02x%02x%02x", c.r, c.g, c.b);
  return buffer;
}

bool isLight(const Rgb& c) {
  return 0.299 * c.r + 0.587 * c.g + 0.114 * c.b > 150.0;
}

/// A round tick step giving about `target` intervals up to `max`.
double niceStep(double max, int target) {
  const double raw = max / target;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / magnitude;
  const double nice = norm <= 1.0   ? 1.0
                      : norm <= 2.0 ? 2.0
                      : norm <= 2.5 ? 2.5
                      : norm <= 5.0 ? 5.0
                                    : 10.0;
  return nice * magnitude;
}

int stepDigits(double step) {
  int digits = 0;
  while (digits < 6 && std::fabs(step * std::pow(10.0, digits) -
                                 std::round(step * std::pow(10.0, digits))) > 1e-6) {
    ++digits;
  }
  return digits;
}

std::string text(double x, double y, const std::string& s, double size,
                 const std::string& attributes = "") {
  std::ostringstream t;
  t << "<text x=\"" << px(x) << "\" y=\"" << px(y) << "\" font-size=\"" << px(size) << "\" "
    << attributes << ">" << escapeXml(s) << "</text>\n";
  return t.str();
}

std::string writeFile(const fs::path& path, const std::string& content) {
  std::ofstream f(path, std::ios::binary);
  f << content;
  f.close();
  if (!f) throw std::runtime_error("cannot write " + path.string());
  return path.string();
}

}  // namespace

const std::vector<BenchMetric>& benchMetrics() {
  static const std::vector<BenchMetric> kAll = {BenchMetric::SuccessRate,
                                                BenchMetric::CollisionIntensity,
                                                BenchMetric::TimeStep, BenchMetric::TimeFirst};
  return kAll;
}

std::string benchMetricSlug(BenchMetric metric) {
  switch (metric) {
    case BenchMetric::SuccessRate:
      return "success";
    case BenchMetric::CollisionIntensity:
      return "collision_intensity";
    case BenchMetric::TimeStep:
      return "time_step";
    case BenchMetric::TimeFirst:
      return "time_first";
  }
  return "metric";
}

std::string benchMetricLabel(BenchMetric metric) {
  switch (metric) {
    case BenchMetric::SuccessRate:
      return "Success rate (%)";
    case BenchMetric::CollisionIntensity:
      return "Collision intensity (%)";
    case BenchMetric::TimeStep:
      return "Time per step at t > 0 (ms)";
    case BenchMetric::TimeFirst:
      return "Time at t = 0 (ms)";
  }
  return "";
}

std::string benchChartSvg(const std::vector<bench::Aggregate>& columns, BenchMetric metric,
                          const std::string& set_title) {
  const std::size_t n = columns.size();
  const int digits = metricDigits(metric);
  const bool whisker = metric == BenchMetric::TimeStep;

  // ---- layout [px] ----
  std::size_t longest = 0;
  for (const auto& a : columns) longest = std::max(longest, a.planner.size());
  const double slot = 100.0;
  const double left = 78.0, top = 86.0, plot_h = 260.0;
  const double legend_w = std::clamp(44.0 + 7.5 * static_cast<double>(longest), 110.0, 280.0);
  const std::string title = metricTitle(metric) + " \u2014 " + set_title;
  const std::string note = metricNote(metric);
  // Wide enough for the title (bold 16 px, about 0.62 em a character) and the note of every
  // metric, so the four charts of a set have one width.
  double title_w = 0.0;
  for (const BenchMetric m : benchMetrics()) {
    const double t = static_cast<double>(utf8Length(metricTitle(m) + " - " + set_title));
    title_w = std::max(
        {title_w, 32.0 + 9.9 * t, 32.0 + 6.7 * static_cast<double>(utf8Length(metricNote(m)))});
  }
  const double plot_w =
      std::max({340.0, slot * static_cast<double>(n), title_w - left - 28.0 - legend_w - 12.0});
  const double legend_x = left + plot_w + 28.0;
  const double width = legend_x + legend_w + 12.0;
  // Tall enough for the legend (a row per planner, and the whisker's).
  const double height =
      std::max(top + plot_h + 62.0, top + 18.0 + 20.0 * static_cast<double>(n + 2) + 12.0);
  const double bottom = top + plot_h;

  // ---- value axis ----
  double max = 0.0;
  for (const auto& a : columns) {
    const double v = whisker ? std::max(a.time_step_ms, a.time_step_p95_ms) : barValue(a, metric);
    if (std::isfinite(v)) max = std::max(max, v);
  }
  double axis_max = 100.0, step = 20.0;
  if (metric != BenchMetric::SuccessRate) {
    if (!(max > 0.0)) max = 1.0;  // nothing to scale: an axis 0 .. 1
    step = niceStep(max * 1.04, 5);
    axis_max = std::ceil(max * 1.04 / step - 1e-9) * step;
  }
  const int tick_digits = stepDigits(step);
  auto y = [&](double v) { return bottom - plot_h * std::clamp(v / axis_max, 0.0, 1.0); };

  std::ostringstream s;
  s << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << px(width) << "\" height=\""
    << px(height) << "\" viewBox=\"0 0 " << px(width) << ' ' << px(height) << "\" font-family=\""
    << kFont << "\">\n"
    << "<title>" << escapeXml(title) << "</title>\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  s << text(16.0, 28.0, title, 16.0, "font-weight=\"bold\" fill=\"#222\"");
  s << text(16.0, 50.0, note, 12.0, "fill=\"#555\"");

  // Grid, ticks and their labels.
  s << "<g class=\"axis\">\n";
  const int ticks = static_cast<int>(std::lround(axis_max / step));
  for (int k = 0; k <= ticks; ++k) {
    const double v = k * step, ty = y(v);
    if (k > 0) {
      s << "<line x1=\"" << px(left) << "\" y1=\"" << px(ty) << "\" x2=\"" << px(left + plot_w)
        << "\" y2=\"" << px(ty) << "\" stroke=\"#e3e3e3\" stroke-width=\"1\"/>\n";
    }
    s << "<line x1=\"" << px(left - 5) << "\" y1=\"" << px(ty) << "\" x2=\"" << px(left)
      << "\" y2=\"" << px(ty) << "\" stroke=\"#333\" stroke-width=\"1\"/>\n";
    s << text(left - 8, ty + 4, fixed(v, tick_digits), 11.0, "text-anchor=\"end\" fill=\"#333\"");
  }
  s << "<line x1=\"" << px(left) << "\" y1=\"" << px(top) << "\" x2=\"" << px(left) << "\" y2=\""
    << px(bottom) << "\" stroke=\"#333\" stroke-width=\"1\"/>\n";
  s << "<line x1=\"" << px(left) << "\" y1=\"" << px(bottom) << "\" x2=\"" << px(left + plot_w)
    << "\" y2=\"" << px(bottom) << "\" stroke=\"#333\" stroke-width=\"1\"/>\n";
  const double label_x = 20.0, label_y = top + plot_h / 2;
  s << "<text x=\"" << px(label_x) << "\" y=\"" << px(label_y) << "\" font-size=\"12\" "
    << "text-anchor=\"middle\" fill=\"#333\" transform=\"rotate(-90 " << px(label_x) << ' '
    << px(label_y) << ")\">" << escapeXml(benchMetricLabel(metric)) << "</text>\n";
  s << "</g>\n";

  if (n == 0) {
    s << text(left + plot_w / 2, top + plot_h / 2, "no planners", 14.0,
              "text-anchor=\"middle\" fill=\"#777\"");
  }

  // Bars, values and planner labels.
  const double slot_w = plot_w / static_cast<double>(std::max<std::size_t>(n, 1));
  const double bar_w = std::min(64.0, 0.62 * slot_w);
  const std::string halo = "stroke=\"white\" stroke-width=\"3\" paint-order=\"stroke\"";
  for (std::size_t i = 0; i < n; ++i) {
    const auto& a = columns[i];
    const Rgb colour = plannerColour(i);
    const double cx = left + slot_w * (static_cast<double>(i) + 0.5);
    const double v = barValue(a, metric);
    const bool finite = std::isfinite(v);
    const double bar_top = finite ? y(v) : bottom;
    const std::string value = fixed(v, digits);
    s << "<g class=\"planner\">\n"
      << "<rect class=\"bar\" data-planner=\"" << escapeXml(a.planner) << "\" x=\""
      << px(cx - bar_w / 2) << "\" y=\"" << px(bar_top) << "\" width=\"" << px(bar_w)
      << "\" height=\"" << px(bottom - bar_top) << "\" fill=\"" << hex(colour) << "\">"
      << "<title>" << escapeXml(a.planner + ": " + value) << "</title></rect>\n";
    if (whisker && finite && std::isfinite(a.time_step_p95_ms)) {
      const double p95 = a.time_step_p95_ms, wy = y(p95);
      const double cap = bar_w * 0.3;
      s << "<g class=\"whisker\" stroke=\"#222\" stroke-width=\"1.5\">"
        << "<line x1=\"" << px(cx) << "\" y1=\"" << px(bar_top) << "\" x2=\"" << px(cx)
        << "\" y2=\"" << px(wy) << "\"/>"
        << "<line x1=\"" << px(cx - cap) << "\" y1=\"" << px(wy) << "\" x2=\"" << px(cx + cap)
        << "\" y2=\"" << px(wy) << "\"/></g>\n";
      if (bottom - bar_top >= 22.0 && bar_top - wy >= 2.0) {
        // Median inside the bar, p95 above the cap.
        s << text(cx, bar_top + 15, value, 12.0,
                  std::string("text-anchor=\"middle\" font-weight=\"bold\" fill=\"") +
                      (isLight(colour) ? "#222" : "white") + "\"");
        s << text(cx, wy - 6, "p95 " + fixed(p95, digits), 11.0,
                  "text-anchor=\"middle\" fill=\"#333\" " + halo);
      } else {
        s << text(cx, std::min(wy, bar_top) - 6, value + " (p95 " + fixed(p95, digits) + ")", 11.0,
                  "text-anchor=\"middle\" font-weight=\"bold\" fill=\"#222\" " + halo);
      }
    } else {
      s << text(cx, bar_top - 6, value, 12.0,
                "text-anchor=\"middle\" font-weight=\"bold\" fill=\"#222\" " + halo);
    }
    // Planner name under the bar, and the counts behind rates.
    const double name_size = std::clamp(
        1.75 * slot_w / std::max<double>(1.0, static_cast<double>(a.planner.size())), 8.0, 12.0);
    s << text(cx, bottom + 18, a.planner, name_size, "text-anchor=\"middle\" fill=\"#222\"");
    std::string counts;
    if (metric == BenchMetric::SuccessRate) {
      counts = std::to_string(a.successes) + "/" + std::to_string(a.runs) + " runs";
    } else if (metric == BenchMetric::CollisionIntensity) {
      counts = std::to_string(a.collided_runs) + "/" + std::to_string(a.runs) + " collided";
    }
    if (!counts.empty()) {
      s << text(cx, bottom + 33, counts, 10.0, "text-anchor=\"middle\" fill=\"#666\"");
    }
    s << "</g>\n";
  }

  // Legend.
  s << "<g class=\"legend\">\n";
  s << text(legend_x, top + 4, "Planner", 12.0, "font-weight=\"bold\" fill=\"#222\"");
  for (std::size_t i = 0; i < n; ++i) {
    const double ly = top + 18 + 20.0 * static_cast<double>(i);
    s << "<rect x=\"" << px(legend_x) << "\" y=\"" << px(ly) << "\" width=\"14\" height=\"14\" "
      << "fill=\"" << hex(plannerColour(i)) << "\"/>\n";
    s << text(legend_x + 20, ly + 11.5, columns[i].planner, 12.0, "fill=\"#222\"");
  }
  if (whisker && n > 0) {
    const double ly = top + 18 + 20.0 * static_cast<double>(n) + 6;
    s << "<g stroke=\"#222\" stroke-width=\"1.5\"><line x1=\"" << px(legend_x + 7) << "\" y1=\""
      << px(ly) << "\" x2=\"" << px(legend_x + 7) << "\" y2=\"" << px(ly + 14) << "\"/><line x1=\""
      << px(legend_x + 2) << "\" y1=\"" << px(ly) << "\" x2=\"" << px(legend_x + 12) << "\" y2=\""
      << px(ly) << "\"/></g>\n";
    s << text(legend_x + 20, ly + 11.5, "p95", 12.0, "fill=\"#222\"");
  }
  s << "</g>\n</svg>\n";
  return s.str();
}

std::string plotFileStem(const std::string& set_name) {
  std::string out;
  for (const char c : set_name) {
    const bool keep =
        std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.';
    out += keep ? c : '_';
  }
  if (out.empty() || out[0] == '.') out = "_" + out;
  return out;
}

std::vector<std::string> writeBenchPlots(const bench::BenchResult& result,
                                         const std::string& directory) {
  const fs::path dir(directory);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir)) {
    throw std::runtime_error("cannot create folder " + directory +
                             (ec ? ": " + ec.message() : std::string()));
  }
  std::vector<std::string> written;
  std::set<std::string> stems;
  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
       << "<title>POSH benchmark</title>\n<style>\n"
       << "body { font-family: " << kFont << "; margin: 24px; color: #222; }\n"
       << ".charts { display: flex; flex-wrap: wrap; gap: 16px; }\n"
       << ".charts img { border: 1px solid #ddd; max-width: 100%; }\n"
       << "</style>\n</head>\n<body>\n<h1>POSH benchmark</h1>\n"
       << "<p>" << result.runs << " Monte-Carlo runs per scene and planner, planning budget "
       << fixed(result.budget, 3) << " s per step, " << result.threads << " thread"
       << (result.threads == 1 ? "" : "s") << ", " << fixed(result.wall_seconds, 1)
       << " s wall time" << (result.started.empty() ? "" : ", started " + result.started)
       << ".</p>\n";
  for (const auto& set : bench::sceneSets(result)) {
    std::string stem = plotFileStem(set.name);
    for (int k = 2; stems.count(stem); ++k) stem = plotFileStem(set.name) + "_" + std::to_string(k);
    stems.insert(stem);
    const std::string set_title = set.name + " " + bench::sceneSetRunsText(result, set);
    const auto columns = bench::sceneSetAggregates(result, set);
    html << "<h2>" << escapeXml(set_title) << "</h2>\n<div class=\"charts\">\n";
    for (const BenchMetric metric : benchMetrics()) {
      const std::string file = stem + "_" + benchMetricSlug(metric) + ".svg";
      written.push_back(writeFile(dir / file, benchChartSvg(columns, metric, set_title)));
      html << "<img src=\"" << escapeXml(file) << "\" alt=\""
           << escapeXml(benchMetricLabel(metric) + ", " + set_title) << "\">\n";
    }
    html << "</div>\n";
  }
  html << "</body>\n</html>\n";
  written.push_back(writeFile(dir / "index.html", html.str()));
  return written;
}

}  // namespace posh::viz
