#pragma once
// Recorded pedestrian tracks in the plain text format that crowd-navigation datasets share (one
// observation per line: frame, person id, x [m], y [m], then optionally more columns such as
// the velocities of the ETH / UCY files as distributed, `frame id x y vx vy`; or another column
// layout, TrackReadOptions::columns; white space or commas between fields; '#' comments and
// blank lines ignored), read at a fixed frame rate and turned into track obstacles of a scene.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "posh/scene/Scene.h"

namespace posh::scene {

/// Limits that protect the reader.
constexpr std::size_t kMaxTrackFileBytes = std::size_t{64} << 20;
constexpr std::size_t kMaxTrackObservations = std::size_t{2} << 20;

/// One person's uninterrupted run of observations. An id that reappears after a gap longer than
/// TrackReadOptions::max_gap_frames starts a new segment (its own obstacle).
struct TrackSegment {
  std::string id;                       ///< person id as written
  int part = 0;                         ///< 0 for the first appearance, 1, 2 ... after each gap
  std::vector<double> times;            ///< frame / fps [s], strictly increasing
  std::vector<Eigen::Vector2d> points;  ///< after the transform [m]
};

/// What reading a file found and did, for the stderr summary.
struct TrackReport {
  std::size_t lines = 0;               ///< observations read
  std::size_t people = 0;              ///< distinct ids
  std::size_t dropped_nonfinite = 0;   ///< observations with NaN / infinite coordinates
  std::size_t dropped_duplicates = 0;  ///< repeated (id, frame) pairs; the first one is kept
  std::size_t reappearances = 0;       ///< gaps that split an id into segments
  std::size_t outside_window = 0;      ///< segments with fewer than 2 samples in the window
  std::size_t imported = 0;            ///< obstacles written
  std::vector<std::string> notes;      ///< one line per event worth telling (capped)
  std::string summary() const;
};

struct TrackReadOptions {
  double fps = 0.0;  ///< frames per second (> 0)
  /// world = scale * R(rotation) * (x, y) + translation.
  double scale = 1.0;
  double rotation = 0.0;  ///< [rad]
  Eigen::Vector2d translation = Eigen::Vector2d::Zero();
  /// A gap of more than this many times the file's frame step splits an id.
  double max_gap_steps = 2.0;
  /// Column layout (parseTrackColumns()): a name per column, frame, id, x and y once each, any
  /// other name a column that is read past; every row then has exactly that many fields.
  /// Empty: frame id x y, and any further columns are ignored.
  std::vector<std::string> columns;
};

/// Most columns a layout may name.
constexpr std::size_t kMaxTrackColumns = 32;

/// A column layout from its text, names separated by white space or commas (e.g. BIWI's obsmat
/// "frame id x z y vx vz vy"). Throws std::invalid_argument when frame, id, x or y is missing
/// or repeated, or for more than kMaxTrackColumns names.
std::vector<std::string> parseTrackColumns(const std::string& text);

/// Reads the file. Throws SceneError(file, line, field, message) for a line with fewer than
/// four fields (or not the layout's number of fields), a field that is not a number, a
/// non-finite frame, fps <= 0, a bad layout, too many observations or an unreadable file.
std::vector<TrackSegment> readTracks(const std::string& path, const TrackReadOptions& options,
                                     TrackReport& report);

/// The segments' part within [t0, t1] [s] as times relative to t0, interpolated at the window's
/// ends when a segment spans them; segments with fewer than 2 samples there are left out (and
/// counted in report.outside_window). One circle of `radius` per segment.
std::vector<Obstacle> tracksInWindow(const std::vector<TrackSegment>& segments, double t0,
                                     double t1, double radius, TrackReport& report);

/// [first, last] sample time over all segments [s]; {0, 0} if there are none.
std::pair<double, double> trackTimeSpan(const std::vector<TrackSegment>& segments);

/// Most copies denserTracks() makes.
constexpr int kMaxTrackCopies = 10;

/// A denser crowd from one recording: the segments and copies - 1 more of them, copy c shifted
/// in time by c / copies of the recording's span [first, last] and wrapped around it (a copy
/// that passes the end goes on from the start, as a segment of its own). Copies walk where
/// the recorded people walked, at other times; ids get "_c<c>" ("_c<c>w" for the wrapped
/// part). Throws std::invalid_argument for copies outside [1, kMaxTrackCopies] or more than
/// kMaxTrackObservations samples in all.
std::vector<TrackSegment> denserTracks(const std::vector<TrackSegment>& segments, int copies);

/// Benchmark family over a recording: the scene cut to the windows [k step, k step + length]
/// [s] of its track obstacles' time span (k = 0, 1, ... while the window fits), each window's
/// tracks shifted to start at 0 and cut as tracksInWindow() does (tracks with fewer than 2
/// samples in a window are left out), the horizon the window rounded down to horizon.dt. The
/// windows are named NAME_wKKK. Other obstacles and the map are kept. A scene without track
/// obstacles, or whose span is shorter than `length`, gives itself alone.
/// Throws std::invalid_argument for length or step <= 0 or more than 10000 windows.
std::vector<Scene> trackWindows(const Scene& scene, double length, double step);

/// "NAME" for a window scene's name "NAME_wKKK", else "".
std::string trackWindowFamily(const std::string& scene_name);

}  // namespace posh::scene
