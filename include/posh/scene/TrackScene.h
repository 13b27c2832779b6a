#pragma once
// A scene from a recording of people (TrackImport.h): one track obstacle per person, the
// workspace around them (or a map's extent), a start and a goal. What `posh scene
// import-tracks` writes and the Python module's posh.import_tracks returns.

#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "posh/scene/Scene.h"
#include "posh/scene/TrackImport.h"

namespace posh::scene {

struct TrackSceneOptions {
  std::string file;  ///< track file (frame id x y per line)
  std::string name = "tracks";
  double fps = 0.0;     ///< frames per second (> 0)
  double radius = 0.0;  ///< person radius [m] (> 0)
  double robot_radius = 0.3;
  double robot_speed = 1.5;  ///< [m/s]
  double dt = 0.5;           ///< horizon step [s]; the horizon is the window rounded down to it
  /// [t0, t1] of the recording [s], times relative to t0; none: the whole recording.
  std::optional<std::pair<double, double>> window;
  /// SCALE ROTATION [rad] TX TY: (x, y) -> SCALE R (x, y) + (TX, TY); none: identity.
  std::optional<std::array<double, 4>> transform;
  /// map_server YAML; the workspace is then the map's extent. "" for none.
  std::string map;
  /// Where the scene will be written ("" = the current folder): the scene names the map
  /// relative to it.
  std::string output;
  std::array<double, 2> start{0.0, 0.0};
  std::array<double, 2> goal{0.0, 0.0};
  /// Column layout of the file (TrackReadOptions::columns, parseTrackColumns()); empty:
  /// frame id x y, further columns ignored.
  std::vector<std::string> columns;
  /// The recording and copies - 1 time-shifted copies of its people (denserTracks()): a denser
  /// crowd on the same walkways. 1: the recording as it is.
  int copies = 1;
};

/// Reads the tracks and builds a validated scene. Without a map, the workspace holds every
/// track point, the start and the goal with a margin of 1 m + radius.
/// @throws SceneError for bad options (field = the option's name), an unreadable or invalid
/// file, a window shorter than one dt, or a start or goal in the map's walls.
Scene importTrackScene(const TrackSceneOptions& options, TrackReport& report);

}  // namespace posh::scene
