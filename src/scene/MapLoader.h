#pragma once
// Reading the `map:` entry of a scene (private to the scene layer): a map_server YAML file
// resolved against the scene file's folder, or the same keys inline.

#include <yaml-cpp/yaml.h>

#include <memory>
#include <string>

#include "posh/scene/OccupancyMap.h"
#include "posh/scene/Scene.h"

namespace posh::scene::loader {

/// Reads and checks the map named by `node` (the value of the scene's `map` key, at `line` of
/// `scene_file`), loads its image and builds the distance field. Throws SceneError naming the
/// file (scene or map YAML or image), the line and the field.
std::shared_ptr<const OccupancyMap> readMap(const YAML::Node& node, const std::string& scene_file,
                                            int line, const Workspace& workspace);

/// The scene's `map:` entry as YAML text (the reference as written, or the inline keys).
std::string mapYaml(const OccupancyMap& map);

}  // namespace posh::scene::loader
