#pragma once
// Shared fixtures for the scene-layer tests: a valid 2D scene text whose line numbers the loader
// tests rely on, and small text-editing helpers.

#include <sstream>
#include <string>
#include <vector>

namespace posh::scene::testing {

// Line numbers matter: loader tests replace single lines and expect errors on them.
inline const char* kValidScene2D =
    "name: test_scene\n"                                                                 // 1
    "workspace: {dimension: 2, lower: [0, 0], upper: [20, 20]}\n"                        // 2
    "robot: {radius: 0.5, max_speed: 3.0}\n"                                             // 3
    "start: [1, 1]\n"                                                                    // 4
    "goal: [19, 19]\n"                                                                   // 5
    "horizon: {duration: 10.0, dt: 0.5}\n"                                               // 6
    "noise: {execution: 0.05, localization: 0.05}\n"                                     // 7
    "seed: 7\n"                                                                          // 8
    "obstacles:\n"                                                                       // 9
    "  - {name: wall, shape: box, size: [8, 1], center: [10, 10], angle: 0.1}\n"         // 10
    "  - {name: disc, shape: circle, radius: 0.8, center: [5, 5]}\n"                     // 11
    "  - {name: tri, shape: polygon, vertices: [[12, 2], [14, 2], [13, 4]]}\n"           // 12
    "  - name: guard\n"                                                                  // 13
    "    shape: box\n"                                                                   // 14
    "    size: [3, 1]\n"                                                                 // 15
    "    center: [10, 14]\n"                                                             // 16
    "    motion: {type: bounce, velocity: [1.5, 0], lower: [6, 14], upper: [14, 14]}\n"  // 17
    "  - name: tree\n"                                                                   // 18
    "    shape: circle\n"                                                                // 19
    "    radius: 1.0\n"                                                                  // 20
    "    center: [15, 8]\n"                                                              // 21
    "    motion: {type: random_acceleration, initial_velocity: [0.3, -0.2],"
    " max_acceleration: 0.5, max_speed: 1.0}\n"  // 22
    "  - {name: walker, shape: circle, radius: 0.5, center: [3, 15],"
    " motion: {type: waypoints, points: [[6, 15], [6, 18]], speed: 1.0}}\n";  // 23

inline const char* kValidScene3D =
    "name: hall_3d\n"                                                                 // 1
    "workspace: {dimension: 3, lower: [0, 0, 0], upper: [20, 20, 8]}\n"               // 2
    "robot: {radius: 0.5}\n"                                                          // 3
    "start: [2, 2, 2]\n"                                                              // 4
    "goal: [18, 18, 4]\n"                                                             // 5
    "horizon: {duration: 12, dt: 0.5}\n"                                              // 6
    "obstacles:\n"                                                                    // 7
    "  - {name: pillar, shape: cylinder, radius: 1, length: 8, center: [7, 7, 4]}\n"  // 8
    "  - {name: beam, shape: box, size: [10, 1, 1], center: [10, 10, 3],"
    " rpy: [0.1, 0.2, -0.785398]}\n"  // 9
    "  - {name: pipe, shape: capsule, radius: 0.5, length: 6, center: [6, 14, 3],"
    " rpy: [1.570796, 0, 0]}\n"  // 10
    "  - {name: ball, shape: sphere, radius: 1.2, center: [10, 4, 3],"
    " motion: {type: waypoints, points: [[10, 16, 5], [4, 10, 3]], speed: 1.5}}\n"  // 11
    "  - {name: drone, shape: sphere, radius: 0.8, center: [16, 12, 5],"
    " motion: {type: random_acceleration, initial_velocity: [-0.5, 0.3, 0.1],"
    " max_acceleration: 0.5, max_speed: 1.0}}\n";  // 12

inline std::vector<std::string> splitLines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

inline std::string joinLines(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

/// `text` with its 1-based line `n` replaced by `replacement` (which may hold several lines or
/// be empty to delete the line).
inline std::string replaceLine(const std::string& text, int n, const std::string& replacement) {
  auto lines = splitLines(text);
  std::string out;
  for (int i = 0; i < static_cast<int>(lines.size()); ++i) {
    if (i + 1 == n) {
      if (!replacement.empty()) out += replacement + "\n";
    } else {
      out += lines[static_cast<std::size_t>(i)] + "\n";
    }
  }
  return out;
}

}  // namespace posh::scene::testing
