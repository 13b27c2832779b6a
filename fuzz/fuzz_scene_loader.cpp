// libFuzzer target for the scene loader: any bytes either load as a scene or raise SceneError.
// Anything else (another exception, a crash, a sanitizer report, a hang or a memory blow-up
// that libFuzzer's -timeout / -rss_limit_mb catch) is a bug. A loaded scene is also written
// back with toYaml and must load again, to the same number of obstacles.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "posh/scene/SceneLoader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  posh::scene::Scene scene;
  try {
    scene = posh::scene::parseScene(text, "fuzz.yaml");
  } catch (const posh::scene::SceneError&) {
    return 0;
  }
  // Any other exception escapes and libFuzzer reports it as a crash.
  const posh::scene::Scene again = posh::scene::parseScene(posh::scene::toYaml(scene), "again");
  if (again.obstacles.size() != scene.obstacles.size()) std::abort();
  return 0;
}
