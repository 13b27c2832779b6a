#include "posh/scene/TrackScene.h"

#include <cmath>
#include <filesystem>
#include <memory>
#include <sstream>
#include <vector>

#include "posh/scene/OccupancyMap.h"
#include "posh/scene/SceneLoader.h"

namespace posh::scene {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void fail(const std::string& file, const std::string& message) {
  throw SceneError(file, 0, "", message);
}

void requirePositive(const std::string& file, const char* option, double v) {
  if (!(v > 0) || !std::isfinite(v)) {
    std::ostringstream s;
    s << option << " must be > 0, got " << v;
    fail(file, s.str());
  }
}

}  // namespace

Scene importTrackScene(const TrackSceneOptions& options, TrackReport& report) {
  const std::string& file = options.file;
  requirePositive(file, "fps", options.fps);
  requirePositive(file, "radius", options.radius);
  requirePositive(file, "robot_radius", options.robot_radius);
  requirePositive(file, "robot_speed", options.robot_speed);
  requirePositive(file, "dt", options.dt);
  TrackReadOptions read;
  read.fps = options.fps;
  read.columns = options.columns;
  if (options.transform) {
    const auto& t = *options.transform;
    if (!(t[0] > 0)) fail(file, "transform: SCALE must be > 0");
    read.scale = t[0];
    read.rotation = t[1];
    read.translation = Eigen::Vector2d(t[2], t[3]);
  }
  double t0 = 0.0, t1 = 0.0;
  if (options.window) {
    std::tie(t0, t1) = *options.window;
    if (!(t1 > t0)) fail(file, "window needs T0 < T1");
  }
  std::vector<TrackSegment> segments = readTracks(file, read, report);
  if (options.copies != 1) {
    try {
      segments = denserTracks(segments, options.copies);
    } catch (const std::invalid_argument& e) {
      throw SceneError(file, 0, "copies", e.what());
    }
  }
  if (!options.window) std::tie(t0, t1) = trackTimeSpan(segments);

  Scene s;
  s.name = options.name;
  s.workspace.dimension = 2;
  s.robot.radius = options.robot_radius;
  s.robot.max_speed = options.robot_speed;
  s.start = Vec3(options.start[0], options.start[1], 0);
  s.goal = Vec3(options.goal[0], options.goal[1], 0);
  const double dt = options.dt;
  const double steps = std::floor((t1 - t0) / dt + 1e-9);
  if (!(steps >= 1)) {
    std::ostringstream m;
    m << "the window [" << t0 << ", " << t1 << "] s is shorter than one --dt step";
    fail(file, m.str());
  }
  s.horizon.dt = dt;
  s.horizon.duration = steps * dt;
  s.obstacles = tracksInWindow(segments, t0, t1, options.radius, report);
  if (!options.map.empty()) {
    s.map = loadMapFile(options.map);
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e300), hi = -lo;
    for (const auto& c : s.map->corners()) {
      lo = lo.cwiseMin(c);
      hi = hi.cwiseMax(c);
    }
    s.workspace.lower << lo, 0;
    s.workspace.upper << hi, 0;
    // The scene names the map relative to where the scene is written.
    s.map = mapWrittenFrom(*s.map, options.output.empty()
                                       ? std::string()
                                       : fs::absolute(options.output).parent_path().string());
    for (const auto* p : {&s.start, &s.goal}) {
      const double clearance = s.map->signedDistance(p->head<2>()) - options.robot_radius;
      if (clearance < 0) {
        std::ostringstream m;
        m << (p == &s.start ? "--start" : "--goal") << " (" << p->x() << ", " << p->y()
          << ") is in the map's walls (clearance " << clearance << " m)";
        fail(options.map, m.str());
      }
    }
  } else {
    // Workspace: every track point, start and goal, with a margin.
    Eigen::Vector2d lo = s.start.head<2>().cwiseMin(s.goal.head<2>()),
                    hi = s.start.head<2>().cwiseMax(s.goal.head<2>());
    for (const auto& o : s.obstacles)
      for (const auto& p : o.motion.points) {
        lo = lo.cwiseMin(p.head<2>());
        hi = hi.cwiseMax(p.head<2>());
      }
    const double margin = 1.0 + options.radius;
    s.workspace.lower << lo.array() - margin, 0;
    s.workspace.upper << hi.array() + margin, 0;
  }
  validateScene(s);
  return s;
}

}  // namespace posh::scene
