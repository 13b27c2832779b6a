#pragma once
/// @file
/// Pictures of an online episode (the paper's figures, alive): a self-contained animated SVG
/// that plays in any browser, and one still SVG per step.

#include <string>

#include "posh/online/Episode.h"
#include "posh/scene/DynamicScene.h"

namespace posh::viz {

struct AnimationOptions {
  double seconds_per_step = 0.25;  ///< playback speed of the animation
  double width_px = 800.0;
  std::string title;  ///< e.g. "narrow_passage - POSH (run 0)"
  /// Obstacle keyframes per step in the animation (linear in between); more is smoother.
  int keyframes_per_step = 4;
};

/// Animated SVG of the whole episode: workspace, moving obstacles, the graph's chains, current
/// best path (red), previous best path (black), travelled path (green), robot and goal, a step
/// counter and a marker when the homotopy class switches. `scene` must be the episode's
/// DynamicScene (same scene and run index) so obstacles move as they did.
std::string episodeAnimation(const online::EpisodeResult& episode, const scene::DynamicScene& scene,
                             const AnimationOptions& options = {});

/// Writes one still SVG per step into `directory` (created if missing) as step_000.svg, ...
/// @return number of files written. @throws std::runtime_error if the files cannot be written.
int writeEpisodeFrames(const online::EpisodeResult& episode, const scene::DynamicScene& scene,
                       const std::string& directory, const AnimationOptions& options = {});

}  // namespace posh::viz
