// Track files: reading (malformed lines, duplicates, NaN, reappearing ids), cutting to a window,
// the benchmark's windows, and `posh scene import-tracks` end to end (exit codes, messages).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "maps/map_test_util.h"
#include "posh/scene/OccupancyMap.h"
#include "posh/scene/SceneLoader.h"
#include "posh/scene/TrackImport.h"

namespace posh::scene {
namespace {

using maps_test::pgmFromRows;
using maps_test::ScratchDir;

// Two people, 10 frames per sample at 25 fps (0.4 s); person 2 has a duplicate frame, a NaN
// and reappears after a gap; person 3 is only seen late.
const char* kTracks =
    "# frame id x y\n"
    "0 1 1.0 1.0\n"
    "0 2 5.0 5.0\n"
    "10,1,1.4,1.0\n"
    "10\t2\t5.0\t5.4\n"
    "10 2 9.0 9.0\n"  // duplicate frame: dropped
    "20 1 1.8 1.0\n"
    "20 2 nan 5.8\n"  // dropped
    "30 1 2.2 1.0\n"
    "30 2 5.0 6.2\n"
    "\n"
    "200 2 6.0 6.0\n"  // after a gap of 6.8 s: a new track
    "210 2 6.0 6.4\n"
    "400 3 3.0 3.0\n"
    "410 3 3.0 3.4\n";

TEST(TrackImport, ReadsSplitsAndReports) {
  ScratchDir dir("read");
  const std::string file = dir.write("t.txt", kTracks);
  TrackReadOptions options;
  options.fps = 25.0;
  TrackReport report;
  const auto segs = readTracks(file, options, report);
  EXPECT_EQ(report.lines, 13u);
  EXPECT_EQ(report.people, 3u);
  EXPECT_EQ(report.dropped_duplicates, 1u);
  EXPECT_EQ(report.dropped_nonfinite, 1u);
  EXPECT_EQ(report.reappearances, 1u);
  ASSERT_EQ(segs.size(), 4u);  // 1, 2 (two parts), 3
  EXPECT_EQ(segs[1].id, "2");
  EXPECT_EQ(segs[1].times.size(), 3u);  // frames 0, 10, 30
  EXPECT_EQ(segs[2].part, 1);
  EXPECT_DOUBLE_EQ(segs[2].times[0], 8.0);
  // Window [0.2, 1.0] s: person 1 interpolated at both ends, times relative to 0.2.
  const auto obstacles = tracksInWindow(segs, 0.2, 1.0, 0.3, report);
  ASSERT_EQ(obstacles.size(), 2u);
  EXPECT_EQ(obstacles[0].name, "person_1");
  EXPECT_DOUBLE_EQ(obstacles[0].motion.times.front(), 0.0);
  EXPECT_NEAR(obstacles[0].motion.points.front().x(), 1.2, 1e-12);
  EXPECT_NEAR(obstacles[0].motion.times.back(), 0.8, 1e-12);
  EXPECT_NEAR(obstacles[0].motion.points.back().x(), 2.0, 1e-12);  // at t = 1.0
  EXPECT_EQ(report.outside_window, 2u);  // person 2's second part and person 3
  // The transform: scale 2, a quarter turn, then (10, 0).
  options.scale = 2.0;
  options.rotation = std::acos(-1.0) / 2;
  options.translation = Eigen::Vector2d(10.0, 0.0);
  TrackReport r2;
  const auto moved = readTracks(file, options, r2);
  EXPECT_NEAR(moved[0].points[0].x(), 8.0, 1e-12);
  EXPECT_NEAR(moved[0].points[0].y(), 2.0, 1e-12);
}

void expectReadError(const std::string& text, int line, const std::string& field,
                     const std::string& words, double fps = 25.0,
                     const std::vector<std::string>& columns = {}) {
  SCOPED_TRACE(words);
  ScratchDir dir("bad");
  const std::string file = dir.write("t.txt", text);
  TrackReadOptions options;
  options.fps = fps;
  options.columns = columns;
  TrackReport report;
  try {
    readTracks(file, options, report);
    ADD_FAILURE() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.file(), file);
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.field(), field) << e.what();
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

TEST(TrackImport, MalformedInputNamesFileAndLine) {
  expectReadError("0 1 1 1\n10 1 1\n", 2, "", "expected at least 4 fields");
  // An explicit layout wants exactly its fields.
  const std::vector<std::string> obsmat = parseTrackColumns("frame id x z y vx vz vy");
  expectReadError("0 1 1 0 1 0 0 0\n10 1 1 0 1 0 0\n", 2, "", "expected 8 fields", 25.0, obsmat);
  expectReadError("0 1 1 0 1 0 0 0 9\n", 1, "", "expected 8 fields", 25.0, obsmat);
  expectReadError("0 1 1 0 1 0 0 0\n10 1 1 0 y 0 0 0\n", 2, "y", "expected a number", 25.0, obsmat);
  expectReadError("0 1 1 1\nten 1 1 1\n", 2, "frame", "finite number");
  expectReadError("0 1 1 1\nnan 1 1 1\n", 2, "frame", "finite number");
  expectReadError("0 1 1 1\n10 1 x 1\n", 2, "x", "expected a number");
  expectReadError("0 1 1 1\n", 0, "fps", "must be > 0", 0.0);
  expectReadError("0 1 1 1\n", 0, "fps", "must be > 0", -25.0);
}

TEST(TrackImport, WindowsOfARecording) {
  Scene s;
  s.name = "rec";
  s.workspace.lower = Vec3(0, 0, 0);
  s.workspace.upper = Vec3(10, 10, 0);
  s.horizon.dt = 0.5;
  s.horizon.duration = 100;
  Obstacle o;
  o.name = "walker";
  o.shape.radius = 0.3;
  o.motion.kind = MotionKind::Track;
  for (int k = 0; k <= 30; ++k) {
    o.motion.times.push_back(k);
    o.motion.points.emplace_back(0.2 * k, 5, 0);
  }
  o.motion.present_from = 0;
  o.motion.present_until = 30;
  s.obstacles.push_back(o);
  const auto windows = trackWindows(s, 10.0, 5.0);
  ASSERT_EQ(windows.size(), 5u);  // starts 0, 5, 10, 15, 20
  EXPECT_EQ(windows[3].name, "rec_w003");
  EXPECT_EQ(trackWindowFamily(windows[3].name), "rec");
  EXPECT_EQ(trackWindowFamily("forest_01"), "");
  EXPECT_DOUBLE_EQ(windows[3].horizon.duration, 10.0);
  ASSERT_EQ(windows[3].obstacles.size(), 1u);
  EXPECT_NEAR(windows[3].obstacles[0].motion.points.front().x(), 3.0, 1e-12);  // t = 15
  EXPECT_EQ(windows[3].obstacles[0].motion.times.back(), 10.0);
  EXPECT_THROW(trackWindows(s, 0.0, 1.0), std::invalid_argument);
  EXPECT_EQ(trackWindows(s, 100.0, 1.0).size(), 1u);  // longer than the recording: itself
}

// Runs the CLI; returns the exit code, stderr in `err`.
int runCli(const std::string& args, std::string& err, const ScratchDir& dir) {
  const std::string err_file = dir.file("stderr.txt");
  const std::string cmd =
      std::string(POSH_CLI) + " " + args + " >" + dir.file("stdout.txt") + " 2>" + err_file;
  const int status = std::system(cmd.c_str());
  std::ifstream in(err_file);
  std::stringstream ss;
  ss << in.rdbuf();
  err = ss.str();
  return WEXITSTATUS(status);
}

TEST(TrackImport, ExtraColumnsAndOtherLayouts) {
  ScratchDir dir("columns");
  // As the ETH / UCY files ship: frame id x y vx vy, tab-separated.
  const std::string six = dir.write("six.txt",
                                    "0\t1\t1.0\t2.0\t0.5\t0.0\n"
                                    "10\t1\t1.2\t2.0\t0.5\t0.0\n"
                                    "0\t2\t4.0\t4.0\t0.0\t0.1\n"
                                    "10\t2\t4.0\t4.04\t0.0\t0.1\n");
  TrackReadOptions options;
  options.fps = 25.0;
  TrackReport report;
  auto segs = readTracks(six, options, report);
  ASSERT_EQ(segs.size(), 2u);
  EXPECT_EQ(report.lines, 4u);
  EXPECT_DOUBLE_EQ(segs[0].points[1].x(), 1.2);
  EXPECT_DOUBLE_EQ(segs[1].points[1].y(), 4.04);
  EXPECT_DOUBLE_EQ(segs[0].times[1], 0.4);
  // BIWI obsmat: frame id x z y vx vz vy; y is the fifth column.
  const std::string obsmat = dir.write("obsmat.txt",
                                       "0 7 1.0 0.0 2.0 0 0 0\n"
                                       "10 7 1.5 0.0 2.5 0 0 0\n");
  options.columns = parseTrackColumns("frame id x z y vx vz vy");
  segs = readTracks(obsmat, options, report);
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_EQ(segs[0].id, "7");
  EXPECT_DOUBLE_EQ(segs[0].points[1].x(), 1.5);
  EXPECT_DOUBLE_EQ(segs[0].points[1].y(), 2.5);
  // Layouts must name frame, id, x and y once each.
  EXPECT_THROW(parseTrackColumns("frame id x"), std::invalid_argument);
  EXPECT_THROW(parseTrackColumns("frame id x y x"), std::invalid_argument);
  EXPECT_EQ(parseTrackColumns("id,frame,y,x").size(), 4u);
}

// People present at time t: segments whose sample times span t.
int presentAt(const std::vector<TrackSegment>& segs, double t) {
  int n = 0;
  for (const auto& s : segs) n += s.times.front() <= t && t <= s.times.back() ? 1 : 0;
  return n;
}

TEST(TrackImport, DenserCopiesAreTheRecordingAtOtherTimes) {
  ScratchDir dir("denser");
  TrackReadOptions options;
  options.fps = 25.0;
  TrackReport report;
  const auto segs = readTracks(dir.write("t.txt", kTracks), options, report);
  const auto [first, last] = trackTimeSpan(segs);  // 0 .. 16.4 s
  const double span = last - first;
  const int copies = 3;
  const auto dense = denserTracks(segs, copies);
  // Every sample is kept once per copy, inside the recording's span.
  std::size_t samples = 0, dense_samples = 0;
  for (const auto& s : segs) samples += s.times.size();
  for (const auto& s : dense) {
    dense_samples += s.times.size();
    for (double t : s.times) {
      EXPECT_GE(t, first - 1e-9);
      EXPECT_LE(t, last + 1e-9);
    }
    for (std::size_t k = 1; k < s.times.size(); ++k) EXPECT_GT(s.times[k], s.times[k - 1]);
  }
  EXPECT_EQ(dense_samples, copies * samples);
  // At any time, the crowd is the recording's at that time and at 1/3 and 2/3 of the span
  // before it (wrapped), counted independently here by the presence intervals. A segment cut
  // by the wrap is absent between its two pieces' samples, so times next to a piece end are
  // left out.
  for (double t = first + 0.05; t < last; t += 0.1) {
    int expected = 0;
    bool near_cut = false;
    for (int c = 0; c < copies; ++c) {
      double u = t - span * c / copies;
      if (u < first) u += span;
      expected += presentAt(segs, u);
      near_cut = near_cut || std::abs(u - first) < 0.5 || std::abs(u - last) < 0.5;
    }
    if (!near_cut) {
      EXPECT_EQ(presentAt(dense, t), expected) << "t = " << t;
    }
  }
  EXPECT_EQ(denserTracks(segs, 1).size(), segs.size());
  EXPECT_THROW(denserTracks(segs, 0), std::invalid_argument);
  EXPECT_THROW(denserTracks(segs, kMaxTrackCopies + 1), std::invalid_argument);
}

TEST(ImportTracksCli, WritesAValidSceneWithTheMapAndReportsDrops) {
  ScratchDir dir("cli");
  const std::string tracks = dir.write("t.txt", kTracks);
  std::vector<std::string> rows(20, std::string(20, '.'));
  rows.front() = rows.back() = std::string(20, '#');
  dir.write("m.pgm", pgmFromRows(rows));
  const std::string map = dir.write("m.yaml", "image: m.pgm\nresolution: 0.5\norigin: [0, 0, 0]\n");
  std::string err;
  const std::string out = dir.file("sub_scene.yaml");
  EXPECT_EQ(runCli("scene import-tracks " + tracks +
                       " --fps 25 --radius 0.3 --window 0 1.2 --start 2 4 --goal 8 8 --map " + map +
                       " --output " + out,
                   err, dir),
            0)
      << err;
  EXPECT_NE(err.find("1 duplicate frames dropped"), std::string::npos) << err;
  EXPECT_NE(err.find("1 non-finite positions dropped"), std::string::npos) << err;
  EXPECT_NE(err.find("1 reappearances"), std::string::npos) << err;
  EXPECT_NE(err.find("t.txt:6: person 2: frame 10 again"), std::string::npos) << err;
  const Scene s = loadScene(out);
  ASSERT_TRUE(s.map);
  EXPECT_EQ(s.obstacles.size(), 2u);
  EXPECT_DOUBLE_EQ(s.workspace.upper.x(), 10.0);
  EXPECT_DOUBLE_EQ(s.horizon.duration, 1.0);
}

TEST(ImportTracksCli, BadInputExitsTwoWithFileAndLine) {
  ScratchDir dir("clibad");
  std::string err;
  const std::string bad = dir.write("bad.txt", "0 1 1 1\n10 1 1\n");
  EXPECT_EQ(runCli("scene import-tracks " + bad + " --fps 25 --radius 0.3 --start 0 0 --goal 1 1",
                   err, dir),
            2);
  EXPECT_NE(err.find("bad.txt:2: expected at least 4 fields"), std::string::npos) << err;
  const std::string recording = dir.write("recording.txt", kTracks);
  EXPECT_EQ(runCli("scene import-tracks " + recording +
                       " --copies 11 --fps 25 --radius 0.3 --start 0 0 --goal 1 1",
                   err, dir),
            2);
  EXPECT_NE(err.find("--copies must be in [1, 10]"), std::string::npos) << err;
  // --columns: a layout the rows do not match names the line; a bad layout is a usage error.
  const std::string five = dir.write("five.txt", "0 1 1 0 1\n10 1 1 0 1 5\n");
  EXPECT_EQ(runCli("scene import-tracks " + five +
                       " --columns 'frame id x z y' --fps 25 --radius 0.3 --start 0 0 --goal 1 1",
                   err, dir),
            2);
  EXPECT_NE(err.find("five.txt:2: expected 5 fields (frame id x z y)"), std::string::npos) << err;
  EXPECT_EQ(runCli("scene import-tracks " + five +
                       " --columns 'frame id x z' --fps 25 --radius 0.3 --start 0 0 --goal 1 1",
                   err, dir),
            2);
  EXPECT_NE(err.find("--columns: "), std::string::npos) << err;
  EXPECT_NE(err.find("no 'y'"), std::string::npos) << err;
  const std::string good = dir.write("good.txt", kTracks);
  EXPECT_EQ(runCli("scene import-tracks " + good + " --fps 0 --radius 0.3 --start 0 0 --goal 1 1",
                   err, dir),
            2);
  EXPECT_NE(err.find("--fps must be > 0"), std::string::npos) << err;
  EXPECT_EQ(runCli("scene import-tracks " + good + " --fps 25 --start 0 0 --goal 1 1", err, dir),
            2);
  EXPECT_EQ(runCli("scene import-tracks " + dir.file("none.txt") +
                       " --fps 25 --radius 0.3 --start 0 0 --goal 1 1",
                   err, dir),
            2);
  EXPECT_NE(err.find("cannot open"), std::string::npos) << err;
  // Start inside the map's walls.
  std::vector<std::string> rows(4, std::string(4, '#'));
  dir.write("m.pgm", pgmFromRows(rows));
  const std::string map = dir.write("m.yaml", "image: m.pgm\nresolution: 1\norigin: [0, 0, 0]\n");
  EXPECT_EQ(runCli("scene import-tracks " + good +
                       " --fps 25 --radius 0.3 --start 1 1 --goal 2 2 --map " + map,
                   err, dir),
            2);
  EXPECT_NE(err.find("--start"), std::string::npos) << err;
}

}  // namespace
}  // namespace posh::scene

namespace posh::scene {
namespace {

TEST(BuildingWorld, CommittedSceneAndRecordingLoad) {
  const std::string dir = std::string(POSH_SOURCE_DIR) + "/scenes/";
  const Scene s = loadScene(dir + "building.yaml");
  ASSERT_TRUE(s.map);
  EXPECT_EQ(s.map->width(), 300);
  EXPECT_EQ(s.map->height(), 200);
  EXPECT_GT(s.obstacles.size(), 5u);
  EXPECT_GT(s.map->signedDistance(s.start.head<2>()), s.robot.radius);
  EXPECT_GT(s.map->signedDistance(s.goal.head<2>()), s.robot.radius);
  const Scene rec = loadScene(dir + "tracks/building_recording.yaml");
  const auto windows = trackWindows(rec, 25.0, 25.0);
  EXPECT_GE(windows.size(), 6u);
  for (const auto& w : windows) EXPECT_NO_THROW(validateScene(w));
}

}  // namespace
}  // namespace posh::scene
