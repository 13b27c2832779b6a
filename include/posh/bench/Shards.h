#pragma once
/// @file
/// Benchmark shards (docs/design.md §14): a campaign split by episode index, run on several
/// machines, processes or Dask tasks, and merged back into the one BenchResult an unsharded
/// run gives (apart from timing fields).
///
/// Shard K of N runs the episodes whose index (BenchResult::at's order: scene-major, then
/// planner, then run) is K modulo N (BenchOptions::shard_index / shard_count). A shard file
/// holds the campaign (runs, first run, budget, scene names, planner columns with their
/// parameters) and every episode it ran with its full metrics, doubles written so that they
/// read back to the same value. Merging checks that all files describe the same campaign and
/// together hold every episode exactly once; the merged result then aggregates as one run does.

#include <cstddef>
#include <string>
#include <vector>

#include "posh/bench/Benchmark.h"

namespace posh::bench {

struct ShardSpec {
  std::size_t index = 0;  ///< K, 0 <= K < N
  std::size_t count = 1;  ///< N
};

/// Parses "K/N" (0 <= K < N <= 1000000). @throws BenchError naming `option`.
ShardSpec parseShard(const std::string& text, const std::string& option = "--shard");

/// The shard file of a (sharded or whole) run: the campaign and the episodes that ran.
std::string toShardJson(const BenchResult& result);

/// One shard file's text and the name its errors use (its path).
struct ShardText {
  std::string name;
  std::string text;
};

/// Merges shard files into one result: episodes at their indices, the campaign from the files
/// (which must agree), threads the largest and wall_seconds the longest of the shards, started
/// the earliest. Scene data is not in the files (scene_data entries are null).
/// @throws BenchError "name:line: message" for a file that is not a shard file, "name: ..." for
/// one of another campaign or an episode twice, and a message naming the missing episodes.
BenchResult mergeShards(const std::vector<ShardText>& shards);

}  // namespace posh::bench
