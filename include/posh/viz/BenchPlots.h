#pragma once
/// @file
/// The benchmark tables as self-contained SVG bar charts (posh bench --plots DIR): one chart per
/// scene set (the Markdown report's grouping, posh::bench::sceneSets) and metric, planners as
/// bars in distinct colours, with a legend, a value axis, the values printed on the bars and a
/// title naming the set and its runs; plus an index.html showing them all.
///
///   DIR/<set>_success.svg               success rate [%]
///   DIR/<set>_collision_intensity.svg   collision intensity [%] (mean over the collided runs)
///   DIR/<set>_time_step.svg             computation time per step at t > 0 [ms]: median bar,
///                                       p95 whisker
///   DIR/<set>_time_first.svg            computation time at t = 0 [ms] (mean)
///   DIR/index.html                      every chart, by set, as relative <img> links

#include <string>
#include <vector>

#include "posh/bench/Benchmark.h"

namespace posh::viz {

enum class BenchMetric { SuccessRate, CollisionIntensity, TimeStep, TimeFirst };

/// Every metric, in the order of the files and of index.html.
const std::vector<BenchMetric>& benchMetrics();

/// The file-name suffix of a metric: "success", "collision_intensity", "time_step",
/// "time_first".
std::string benchMetricSlug(BenchMetric metric);

/// The axis label of a metric, e.g. "Success rate (%)".
std::string benchMetricLabel(BenchMetric metric);

/// One bar chart: a bar per entry of `columns` (one planner each, in order), labelled with
/// Aggregate::planner. `set_title` names the set in the title, e.g.
/// "forest (4 scenes, 40 runs per planner)". A non-finite value draws an empty bar and prints "-".
std::string benchChartSvg(const std::vector<bench::Aggregate>& columns, BenchMetric metric,
                          const std::string& set_title);

/// A scene-set name as a file-name stem: letters, digits, '-', '_' and '.' kept, anything
/// else '_' (an empty name or one starting with '.' gets a leading '_').
std::string plotFileStem(const std::string& set_name);

/// Writes every chart of `result` and index.html into `directory` (created if missing).
/// @return the paths written, index.html last. @throws std::runtime_error if a file cannot be
/// written.
std::vector<std::string> writeBenchPlots(const bench::BenchResult& result,
                                         const std::string& directory);

}  // namespace posh::viz
