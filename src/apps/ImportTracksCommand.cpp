// posh scene import-tracks FILE --fps F --radius R [--window T0 T1] [--transform S A TX TY]
//                          [--map MAP.yaml] --start X Y --goal X Y [--columns LAYOUT]
//                          [--output SCENE.yaml] ...
// Turns a frame/id/x/y track file into a scene with one track obstacle per person.
#include <cmath>
#include <filesystem>
#include <iostream>
#include <string>

#include "CliUtil.h"
#include "Commands.h"
#include "posh/scene/OccupancyMap.h"
#include "posh/scene/SceneLoader.h"
#include "posh/scene/TrackImport.h"

namespace posh::apps {

namespace {

namespace fs = std::filesystem;

const char* kImportUsage =
    "usage: posh scene import-tracks FILE --fps F --radius R --start X Y --goal X Y\n"
    "           [--window T0 T1] [--transform SCALE ROTATION TX TY] [--map MAP.yaml]\n"
    "           [--name NAME] [--robot-radius R] [--robot-speed V] [--dt DT]\n"
    "           [--columns LAYOUT] [--output SCENE.yaml]\n"
    "  FILE: one observation per line, 'frame id x y' and optionally more columns, which are\n"
    "  ignored (the ETH / UCY files as distributed: frame id x y vx vy); white space or\n"
    "  commas; '#' comments. --columns names another layout, one name per column, frame, id,\n"
    "  x and y once each, other names skipped, e.g. BIWI's obsmat: --columns 'frame id x z y\n"
    "  vx vz vy'; every row then has exactly that many fields.\n"
    "  Time is frame / F [s]; --window keeps [T0, T1] of it (default: the whole recording),\n"
    "  times relative to T0. --transform maps (x, y) to SCALE * R(ROTATION [rad]) (x, y) +\n"
    "  (TX, TY). --map names a map_server YAML: the workspace is the map's extent and the\n"
    "  scene refers to it relative to --output. The horizon is the window rounded down to\n"
    "  DT (default 0.5 s). A summary of what was dropped or split goes to stderr.\n"
    "exit codes: 0 ok, 1 runtime failure, 2 invalid input\n";

struct Point2 {
  double x = 0, y = 0;
};

}  // namespace

int importTracksCommand(const Args& args) {
  std::string file, output, map_path, name = "tracks";
  scene::TrackReadOptions read;
  double radius = -1.0, robot_radius = 0.3, robot_speed = 1.5, dt = 0.5;
  bool have_window = false, have_start = false, have_goal = false, have_fps = false;
  double t0 = 0.0, t1 = 0.0;
  Point2 start, goal;
  try {
    const auto positive = [](const std::string& option, const std::string& v, double& target,
                             bool name_value) {
      target = parseNumber(option, v);
      if (!(target > 0)) {
        throw UsageError(option + " must be > 0" + (name_value ? ", got " + v : std::string()));
      }
    };
    const auto point = [&](const std::string& option, Point2& p, bool& have) {
      return [option, target = &p, given = &have](const std::vector<std::string>& v) {
        target->x = parseNumber(option, v[0]);
        target->y = parseNumber(option, v[1]);
        *given = true;
      };
    };
    ArgParser()
        .flag("--help", [] { throw HelpRequested{}; })  // anywhere, as -h
        .positional([&file](const std::string& a) {
          if (a == "-h") throw HelpRequested{};
          if (!file.empty()) throw UsageError("import-tracks takes one FILE");
          file = a;
        })
        .values("--window", 2,
                [&](const std::vector<std::string>& v) {
                  t0 = parseNumber("--window", v[0]);
                  t1 = parseNumber("--window", v[1]);
                  have_window = true;
                })
        .values("--start", 2, point("--start", start, have_start))
        .values("--goal", 2, point("--goal", goal, have_goal))
        .values("--transform", 4,
                [&](const std::vector<std::string>& v) {
                  read.scale = parseNumber("--transform", v[0]);
                  read.rotation = parseNumber("--transform", v[1]);
                  read.translation.x() = parseNumber("--transform", v[2]);
                  read.translation.y() = parseNumber("--transform", v[3]);
                  if (!(read.scale > 0)) throw UsageError("--transform: SCALE must be > 0");
                })
        .option("--fps",
                [&](const std::string& v) {
                  positive("--fps", v, read.fps, true);
                  have_fps = true;
                })
        .option("--radius", [&](const std::string& v) { positive("--radius", v, radius, true); })
        .option("--columns",
                [&](const std::string& v) {
                  try {
                    read.columns = scene::parseTrackColumns(v);
                  } catch (const std::invalid_argument& e) {
                    throw UsageError(std::string("--columns: ") + e.what());
                  }
                })
        .option("--map", map_path)
        .option("--output", output)
        .option("--name", name)
        .option("--robot-radius",
                [&](const std::string& v) { positive("--robot-radius", v, robot_radius, false); })
        .option("--robot-speed",
                [&](const std::string& v) { positive("--robot-speed", v, robot_speed, false); })
        .option("--dt", [&](const std::string& v) { positive("--dt", v, dt, false); })
        .parse(args);
    if (file.empty()) throw UsageError("import-tracks needs a track FILE");
    if (!have_fps) throw UsageError("import-tracks needs --fps F");
    if (radius <= 0) throw UsageError("import-tracks needs --radius R");
    if (!have_start || !have_goal)
      throw UsageError("import-tracks needs --start X Y and --goal X Y");
    if (have_window && !(t1 > t0)) throw UsageError("--window needs T0 < T1");
  } catch (const HelpRequested&) {
    std::cout << kImportUsage;
    return 0;
  } catch (const UsageError& e) {
    std::cerr << "posh scene import-tracks: " << e.what() << "\n" << kImportUsage;
    return 2;
  }
  try {
    scene::TrackReport report;
    const auto segments = scene::readTracks(file, read, report);
    if (!have_window) {
      const auto span = scene::trackTimeSpan(segments);
      t0 = span.first;
      t1 = span.second;
    }
    scene::Scene s;
    s.name = name;
    s.workspace.dimension = 2;
    s.robot.radius = robot_radius;
    s.robot.max_speed = robot_speed;
    s.start = scene::Vec3(start.x, start.y, 0);
    s.goal = scene::Vec3(goal.x, goal.y, 0);
    const double steps = std::floor((t1 - t0) / dt + 1e-9);
    if (!(steps >= 1)) {
      std::cerr << "error " << file << ": the window [" << t0 << ", " << t1
                << "] s is shorter than one --dt step\n";
      return 2;
    }
    s.horizon.dt = dt;
    s.horizon.duration = steps * dt;
    s.obstacles = scene::tracksInWindow(segments, t0, t1, radius, report);
    if (!map_path.empty()) {
      s.map = scene::loadMapFile(map_path);
      Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e300), hi = -lo;
      for (const auto& c : s.map->corners()) {
        lo = lo.cwiseMin(c);
        hi = hi.cwiseMax(c);
      }
      s.workspace.lower << lo, 0;
      s.workspace.upper << hi, 0;
      // The scene names the map relative to where the scene is written (the field is rebuilt
      // with that reference, as the loader would).
      scene::MapSpec spec = s.map->spec();
      const fs::path base =
          output.empty() ? fs::current_path() : fs::absolute(output).parent_path();
      spec.reference = fs::relative(fs::absolute(map_path), base).string();
      auto cells = std::vector<scene::OccupancyMap::Cell>();
      cells.reserve(static_cast<std::size_t>(s.map->width()) * s.map->height());
      for (int j = 0; j < s.map->height(); ++j)
        for (int i = 0; i < s.map->width(); ++i) cells.push_back(s.map->cell(i, j));
      s.map = std::make_shared<const scene::OccupancyMap>(s.map->width(), s.map->height(),
                                                          std::move(cells), spec);
      for (const auto* p : {&s.start, &s.goal}) {
        const double clearance = s.map->signedDistance(p->head<2>()) - robot_radius;
        if (clearance < 0) {
          std::cerr << "error " << map_path << ": " << (p == &s.start ? "--start" : "--goal")
                    << " (" << p->x() << ", " << p->y() << ") is in the map's walls (clearance "
                    << clearance << " m)\n";
          return 2;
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
      const double margin = 1.0 + radius;
      s.workspace.lower << lo.array() - margin, 0;
      s.workspace.upper << hi.array() + margin, 0;
    }
    scene::validateScene(s);
    std::string command = "posh scene import-tracks";
    for (const auto& a : args) command += " " + a;
    const std::string yaml = "# Generated by: " + command + "\n" + scene::toYaml(s);
    std::cerr << "posh scene import-tracks: " << file << ": " << report.summary() << "\n";
    for (const auto& n : report.notes) std::cerr << "  " << n << "\n";
    if (output.empty()) {
      std::cout << yaml;
    } else {
      writeFile(output, yaml);
      // Check that what was written reads back (map reference resolved from its folder).
      scene::loadScene(output);
      std::cerr << "wrote " << output << ": " << scene::describe(s) << "\n";
    }
  } catch (const scene::SceneError& e) {
    std::cerr << "error " << e.what() << "\n";
    return 2;
  }
  return 0;
}

}  // namespace posh::apps
