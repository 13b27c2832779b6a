#pragma once
/// @file
/// Outputs of the benchmark (docs/design.md §9):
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

/// A scene set of the tables (and plots): the scenes whose sceneSet() is `name`.
struct SceneSetGroup {
  std::string name;                 ///< "forest", or the scene's own name
  std::vector<std::size_t> scenes;  ///< indices into result.scenes, in input order
};

/// The scene sets of result.scenes in order of first appearance; one table of the Markdown
/// report (and one set of --plots charts) each.
std::vector<SceneSetGroup> sceneSets(const BenchResult& result);

/// What a set's heading says after its name: what each planner's figures pool, as
/// "(2 scenes × 4 runs = 8 episodes per planner)" for a set of several scenes or one named
/// differently from its scene, else "(4 runs per planner)".
std::string sceneSetRunsText(const BenchResult& result, const SceneSetGroup& set);

/// One aggregate per planner (in column order) over the scenes of `set`, labelled set.name.
std::vector<Aggregate> sceneSetAggregates(const BenchResult& result, const SceneSetGroup& set);

/// The OMPL log of one scene (index into result.scenes).
std::string toOmplLog(const BenchResult& result, std::size_t scene);

/// File name of the OMPL log of `scene` when --ompl-log is `path`: "{scene}" in the path is
/// replaced by the scene name; otherwise, with several scenes, ".<scene>" is inserted before
/// the extension (an OMPL log holds one experiment); with one scene, the path itself.
std::string omplLogPath(const std::string& path, const std::string& scene, std::size_t scenes);

}  // namespace posh::bench
