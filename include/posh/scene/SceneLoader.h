#pragma once
// Strict YAML scene loading (docs/design.md §8). Every error names the file, the line and the
// field.

#include <stdexcept>
#include <string>

#include "posh/scene/Scene.h"

namespace posh::scene {

/// A scene file that could not be read or is invalid. what() is "file:line: field: message".
class SceneError : public std::runtime_error {
 public:
  SceneError(std::string file, int line, std::string field, const std::string& message);
  const std::string& file() const { return file_; }
  int line() const { return line_; }  ///< 1-based; 0 when the file could not be read at all
  const std::string& field() const { return field_; }  ///< e.g. "obstacles[3].motion.velocity"

 private:
  std::string file_;
  int line_;
  std::string field_;
};

/// Reads and validates a scene file. Throws SceneError for any problem, never anything else.
/// Any input bytes are safe: files over 4 MiB, flow or block nesting deeper than 64 levels and
/// more than 100000 obstacles / vertices / waypoints are rejected before they can exhaust the
/// stack or memory.
Scene loadScene(const std::string& path);

/// Parses and validates YAML text; `file` is used in error messages only.
Scene parseScene(const std::string& yaml_text, const std::string& file = "<string>");

/// Checks the semantic rules (sizes, convexity, bounds, horizon ...) of a scene built in code.
/// Throws SceneError naming the field.
void validateScene(const Scene& scene);

/// Writes a scene back as YAML that loadScene() reads to an equal scene.
std::string toYaml(const Scene& scene);

}  // namespace posh::scene
