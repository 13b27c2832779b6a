#pragma once
// Semantic rules of a scene (docs/design.md §8), shared by the YAML loader and validateScene() so
// that a scene built in code and a scene read from a file are held to exactly the same checks.
// Private to the scene layer.

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "posh/scene/Scene.h"
#include "posh/scene/SceneLimits.h"

namespace posh::scene::loader {

// Counts that keep a hostile file from allocating or looping without limit (SceneLimits.h).
using limits::kMaxLayers;
using limits::kMaxObstacles;
using limits::kMaxVertices;
using limits::kMaxWaypoints;

/// Maps a dotted field path ("obstacles[2].motion.velocity") to its 1-based line, 0 if unknown.
using LineOf = std::function<int(const std::string& field)>;

/// Throws SceneError(file, lineOf(field), field, message) at the first broken rule.
void checkSceneRules(const Scene& scene, const std::string& file, const LineOf& line_of);

/// Why a vertex list is not a valid convex polygon (either orientation), or "" if it is.
std::string polygonProblem(const std::vector<Eigen::Vector2d>& vertices);

/// Signed area (positive for counter-clockwise) [m^2].
double signedArea(const std::vector<Eigen::Vector2d>& vertices);

/// True for a name matching [A-Za-z0-9_-]+.
bool isValidName(const std::string& name);

/// formatNumber's text with a plain exponent as SceneLimits.h writes it: "1e6", "1e-4".
std::string numberText(double value);

/// Why a coordinate is outside the scene range (SceneLimits.h), or "" if it is inside.
std::string coordinateProblem(int component, double value);

/// Most characters of user input an error message quotes.
constexpr std::size_t kMaxQuoted = 200;

/// `text` cut to its first `max_chars` characters, marked "... (N bytes)" when cut.
std::string clip(const std::string& text, std::size_t max_chars = kMaxQuoted);

/// Shortest decimal text that reads back to the same double.
std::string formatNumber(double value);

}  // namespace posh::scene::loader
