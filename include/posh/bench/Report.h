#pragma once
/// @file
/// Outputs of the benchmark (DESIGN.md §9):
///  - JSON: {"runs_per_scene", "results": [per (planner, scene)], "totals": [per planner,
///    "scene": "all"]}; every entry has the paper's fields plus an "extra" object.
///  - Markdown: one table per scene set in the layout of the paper's Tables I-III (rows =
///    metrics, columns = planners, the best value bold as the paper bolds it), then a table per
///    (scene, planner).
///  - OMPL benchmark log (the text format of ompl::tools::Benchmark, read by
///    ompl_benchmark_statistics into a Planner Arena database): one experiment per scene, each
///    episode one run of its planner.

#include <string>
#include <vector>

#include "posh/bench/Benchmark.h"

namespace posh::bench {

std::string toJson(const BenchResult& result);

std::string toMarkdown(const BenchResult& result);

/// The OMPL log of one scene (index into result.scenes).
std::string toOmplLog(const BenchResult& result, std::size_t scene);

/// File name of the OMPL log of `scene` when --ompl-log is `path`: "{scene}" in the path is
/// replaced by the scene name; otherwise, with several scenes, ".<scene>" is inserted before
/// the extension (an OMPL log holds one experiment); with one scene, the path itself.
std::string omplLogPath(const std::string& path, const std::string& scene, std::size_t scenes);

}  // namespace posh::bench
