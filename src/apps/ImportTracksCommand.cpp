// posh scene import-tracks FILE --fps F --radius R [--window T0 T1] [--transform S A TX TY]
//                          [--map MAP.yaml] --start X Y --goal X Y [--columns LAYOUT]
//                          [--output SCENE.yaml] ...
// Turns a frame/id/x/y track file into a scene with one track obstacle per person.
#include <iostream>
#include <string>

#include "CliUtil.h"
#include "Commands.h"
#include "posh/scene/SceneLoader.h"
#include "posh/scene/TrackImport.h"
#include "posh/scene/TrackScene.h"

namespace posh::apps {

namespace {

const char* kImportUsage =
    "usage: posh scene import-tracks FILE --fps F --radius R --start X Y --goal X Y\n"
    "           [--window T0 T1] [--transform SCALE ROTATION TX TY] [--map MAP.yaml]\n"
    "           [--name NAME] [--robot-radius R] [--robot-speed V] [--dt DT]\n"
    "           [--columns LAYOUT] [--copies K] [--output SCENE.yaml]\n"
    "  FILE: one observation per line, 'frame id x y' and optionally more columns, which are\n"
    "  ignored (the ETH / UCY files as distributed: frame id x y vx vy); white space or\n"
    "  commas; '#' comments. --columns names another layout, one name per column, frame, id,\n"
    "  x and y once each, other names skipped, e.g. BIWI's obsmat: --columns 'frame id x z y\n"
    "  vx vz vy'; every row then has exactly that many fields.\n"
    "  Time is frame / F [s]; --window keeps [T0, T1] of it (default: the whole recording),\n"
    "  times relative to T0. --transform maps (x, y) to SCALE * R(ROTATION [rad]) (x, y) +\n"
    "  (TX, TY). --map names a map_server YAML: the workspace is the map's extent and the\n"
    "  scene refers to it relative to --output. The horizon is the window rounded down to\n"
    "  DT (default 0.5 s). --copies K adds K - 1 copies of the recorded people shifted in time\n"
    "  by multiples of 1/K of the recording (wrapped around it): a K times denser crowd on the\n"
    "  same walkways. A summary of what was dropped or split goes to stderr.\n"
    "exit codes: 0 ok, 1 runtime failure, 2 invalid input\n";

struct Point2 {
  double x = 0, y = 0;
};

}  // namespace

int importTracksCommand(const Args& args) {
  std::string file, output, map_path, name = "tracks";
  scene::TrackReadOptions read;
  double radius = -1.0, robot_radius = 0.3, robot_speed = 1.5, dt = 0.5;
  int copies = 1;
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
        .option("--copies",
                [&](const std::string& v) {
                  copies = static_cast<int>(parseCountIn(
                      "--copies", v, 1, static_cast<std::uint64_t>(scene::kMaxTrackCopies)));
                })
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
    scene::TrackSceneOptions o;
    o.file = file;
    o.name = name;
    o.fps = read.fps;
    o.columns = read.columns;
    o.radius = radius;
    o.robot_radius = robot_radius;
    o.robot_speed = robot_speed;
    o.dt = dt;
    o.copies = copies;
    if (have_window) o.window = std::make_pair(t0, t1);
    o.transform = {read.scale, read.rotation, read.translation.x(), read.translation.y()};
    o.map = map_path;
    o.output = output;
    o.start = {start.x, start.y};
    o.goal = {goal.x, goal.y};
    scene::TrackReport report;
    const scene::Scene s = scene::importTrackScene(o, report);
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
