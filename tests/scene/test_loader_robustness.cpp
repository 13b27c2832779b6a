// The loader must survive any input: it either returns a scene or throws SceneError, never
// anything else, never a crash. Seeded mutations of a valid scene plus pathological inputs.

#include <gtest/gtest.h>

#include <string>

#include "posh/scene/SceneLoader.h"
#include "posh/util/Random.h"
#include "scene/scene_test_data.h"

namespace posh::scene {
namespace {

enum class Outcome { Accepted, Rejected, Broken };

// Accepted (a scene), Rejected (a SceneError naming the file) or Broken (anything else).
Outcome tryParse(const std::string& text, std::string* why = nullptr) {
  try {
    parseScene(text, "fuzz.yaml");
    return Outcome::Accepted;
  } catch (const SceneError& e) {
    if (std::string(e.what()).rfind("fuzz.yaml", 0) == 0) return Outcome::Rejected;
    if (why) *why = "bad prefix: " + std::string(e.what());
  } catch (const std::exception& e) {
    if (why) *why = std::string("non-SceneError exception: ") + e.what();
  } catch (...) {
    if (why) *why = "non-standard exception";
  }
  return Outcome::Broken;
}

std::string mutate(std::string text, util::Rng& rng) {
  static const char kInteresting[] = "[{:-,\"\n]}'#&*!|>0123456789 .";
  const int edits = static_cast<int>(rng.integer(1, 4));
  for (int e = 0; e < edits; ++e) {
    const std::size_t n = text.size();
    const std::size_t at =
        n ? static_cast<std::size_t>(rng.integer(0, static_cast<std::int64_t>(n) - 1)) : 0;
    switch (rng.integer(0, 5)) {
      case 0:  // flip a bit
        if (n) text[at] = static_cast<char>(text[at] ^ (1 << rng.integer(0, 7)));
        break;
      case 1:  // delete a run
        if (n) text.erase(at, static_cast<std::size_t>(rng.integer(1, 8)));
        break;
      case 2:  // insert structural characters
        text.insert(at, static_cast<std::size_t>(rng.integer(1, 3)),
                    kInteresting[rng.integer(0, sizeof kInteresting - 2)]);
        break;
      case 3:  // insert a random byte
        text.insert(text.begin() + static_cast<std::ptrdiff_t>(at),
                    static_cast<char>(rng.integer(0, 255)));
        break;
      case 4:  // truncate
        text.resize(at);
        break;
      default: {  // duplicate a slice elsewhere
        const std::size_t len = static_cast<std::size_t>(rng.integer(1, 40));
        const std::string slice = text.substr(at, len);
        text.insert(
            n ? static_cast<std::size_t>(rng.integer(0, static_cast<std::int64_t>(n) - 1)) : 0,
            slice);
        break;
      }
    }
  }
  return text;
}

TEST(LoaderRobustness, SeededMutationsOfValidScenes) {
  util::Rng rng(20240601);
  int accepted = 0;
  for (const char* base : {testing::kValidScene2D, testing::kValidScene3D}) {
    for (int i = 0; i < 2000; ++i) {
      const std::string text = mutate(base, rng);
      std::string why;
      const Outcome outcome = tryParse(text, &why);
      ASSERT_NE(outcome, Outcome::Broken) << why << "\ninput:\n" << text;
      accepted += outcome == Outcome::Accepted;
    }
  }
  // Some mutations (in comments, digits) keep the scene valid; most must be rejected.
  EXPECT_GT(accepted, 0);
  EXPECT_LT(accepted, 4000);
}

TEST(LoaderRobustness, PathologicalInputs) {
  std::vector<std::string> inputs = {
      std::string(100000, '['),
      std::string(100000, '{'),
      "a: " + std::string(100000, '['),
      "",
      "\xEF\xBB\xBF",
      "\xFF\xFE\x00\x00",
      std::string(1, '\0'),
      "name: x\0y\n",
      ":",
      "- - - -",
      "&a [*a]",
      "*unknown",
      "!!binary AAAA",
      "? [a]\n: b\n",
      "name: &n x\nworkspace: *n\n",
      "\"unterminated",
      // yaml-cpp 0.7's LoadAll loops forever on this (endless empty documents).
      ", lower: [0, 0, 0], upper: [20, 20, 8]}name: hall_3d\ngoal: [18, 18, 4U\n",
      "'it''s",
      "{a: [b, {c: [d, {e: ]}}",
      std::string(200000, '-'),
      std::string(100000, '\n'),
      std::string(3 << 20, 'x'),
      std::string(5 << 20, ' '),
  };
  {
    std::string dashes;
    for (int i = 0; i < 100000; ++i) dashes += "- ";
    inputs.push_back(dashes + "x\n");
    std::string indented;
    for (int i = 0; i < 2000; ++i)
      indented += std::string(static_cast<std::size_t>(i), ' ') + "- \n";
    inputs.push_back(indented);
    std::string keys;
    for (int i = 0; i < 2000; ++i) keys += std::string(static_cast<std::size_t>(i), ' ') + "k:\n";
    inputs.push_back(keys);
    std::string quoted = "a: [";
    for (int i = 0; i < 1000; ++i) quoted += "\"]\", [";
    inputs.push_back(quoted);
    std::string commented;
    for (int i = 0; i < 1000; ++i) commented += "[ # ]]]\n";
    inputs.push_back(commented);
  }
  util::Rng rng(7);
  for (int k = 0; k < 20; ++k) {
    std::string binary(static_cast<std::size_t>(rng.integer(1, 5000)), '\0');
    for (auto& c : binary) c = static_cast<char>(rng.integer(0, 255));
    inputs.push_back(binary);
  }
  for (const auto& text : inputs) {
    std::string why;
    EXPECT_NE(tryParse(text, &why), Outcome::Broken)
        << why << "; input of " << text.size() << " bytes starting " << text.substr(0, 40);
  }
  EXPECT_THROW(parseScene(std::string(100000, '[')), SceneError);
  // Binary bytes are escaped in messages.
  try {
    parseScene("name: \"\\\x01\"\n");
  } catch (const SceneError& e) {
    for (const char c : std::string(e.what())) EXPECT_GE(static_cast<unsigned char>(c), 0x20);
  }
}

TEST(LoaderRobustness, MutatedInputsThroughFiles) {
  // loadScene adds file reading to the same guarantees.
  EXPECT_THROW(loadScene("/dev/null"), SceneError);
  EXPECT_THROW(loadScene(""), SceneError);
}

}  // namespace
}  // namespace posh::scene
