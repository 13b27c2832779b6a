#pragma once
/// @file
/// The JSON of one online episode, as `posh run --json` writes it and the Python module's
/// posh.run reads it: the metrics, the executed trajectory [t, x, y, z, in_collision] and one
/// object per step ("steps_detail").

#include <string>

#include "posh/online/Episode.h"

namespace posh::bench {

std::string episodeJson(const online::EpisodeResult& result);

}  // namespace posh::bench
