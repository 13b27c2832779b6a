// Episode pictures: the animated SVG is well-formed enough for a browser (balanced elements,
// SMIL animations in step with one loop), and writeEpisodeFrames writes one still per step.

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "posh/online/Episode.h"
#include "posh/scene/DynamicScene.h"
#include "posh/scene/SceneLoader.h"
#include "posh/viz/EpisodeAnimation.h"

namespace posh::viz {
namespace {

namespace fs = std::filesystem;

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + what.size())) {
    ++n;
  }
  return n;
}

// Checks that every element is closed in order (a light XML well-formedness check: tags,
// attribute quoting, no stray '<' or '&'). Returns "" or a description of the first problem.
std::string checkBalanced(const std::string& xml, std::map<std::string, int>* elements) {
  std::vector<std::string> stack;
  std::size_t i = 0;
  if (xml.rfind("<?xml", 0) == 0) i = xml.find("?>") + 2;
  while (i < xml.size()) {
    const std::size_t lt = xml.find('<', i);
    const std::string text = xml.substr(i, lt == std::string::npos ? std::string::npos : lt - i);
    for (std::size_t a = text.find('&'); a != std::string::npos; a = text.find('&', a + 1)) {
      const std::size_t semi = text.find(';', a);
      if (semi == std::string::npos || semi - a > 6) return "bad entity in text near " + text;
    }
    if (lt == std::string::npos) break;
    const std::size_t gt = xml.find('>', lt);
    if (gt == std::string::npos) return "unterminated tag";
    const std::string tag = xml.substr(lt + 1, gt - lt - 1);
    if (tag.empty()) return "empty tag";
    if (count(tag, "\"") % 2 != 0) return "unbalanced quotes in <" + tag + ">";
    if (tag[0] == '/') {
      const std::string name = tag.substr(1);
      if (stack.empty() || stack.back() != name) {
        return "</" + name + "> closes <" + (stack.empty() ? "" : stack.back()) + ">";
      }
      stack.pop_back();
    } else {
      const std::string name = tag.substr(0, tag.find_first_of(" \n/"));
      if (stack.empty() && name != "svg") return "element outside <svg>: " + name;
      ++(*elements)[name];
      if (tag.back() != '/') stack.push_back(name);
    }
    i = gt + 1;
  }
  if (!stack.empty()) return "unclosed <" + stack.back() + ">";
  return "";
}

// All dur="..." values of the document.
std::vector<std::string> durations(const std::string& svg) {
  std::vector<std::string> out;
  for (std::size_t p = svg.find(" dur=\""); p != std::string::npos;
       p = svg.find(" dur=\"", p + 1)) {
    const std::size_t b = p + 6;
    out.push_back(svg.substr(b, svg.find('"', b) - b));
  }
  return out;
}

struct Episode {
  std::shared_ptr<const scene::Scene> scene;
  online::EpisodeResult result;
};

// A short narrow_passage episode with POSH (the scene's horizon cut to 3 s).
const Episode& shortEpisode() {
  static const Episode episode = [] {
    scene::Scene s = scene::loadScene(std::string(POSH_SOURCE_DIR) + "/scenes/narrow_passage.yaml");
    s.horizon.duration = 3.0;
    Episode e;
    e.scene = std::make_shared<const scene::Scene>(s);
    online::EpisodeOptions o;
    o.planner = "POSH";
    o.budget = 0.05;
    o.record = true;
    e.result = online::runEpisode(e.scene, o);
    return e;
  }();
  return episode;
}

TEST(EpisodeAnimation, IsAWellFormedLoopingSvg) {
  const Episode& e = shortEpisode();
  ASSERT_FALSE(e.result.steps.empty());
  const scene::DynamicScene dyn(e.scene, e.result.run);
  AnimationOptions options;
  options.title = "narrow <passage> & POSH";
  const std::string svg = episodeAnimation(e.result, dyn, options);

  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_NE(svg.find("<svg xmlns=\"http://www.w3.org/2000/svg\""), std::string::npos);
  std::map<std::string, int> elements;
  EXPECT_EQ(checkBalanced(svg, &elements), "");
  EXPECT_EQ(elements["svg"], 1);
  EXPECT_NE(svg.find("narrow &lt;passage&gt; &amp; POSH"), std::string::npos);
  EXPECT_EQ(svg.find("<script"), std::string::npos);

  // One visibility-animated group per step for the paths and one for the counter, plus the
  // moving guard's and the robot's translations and the travelled path's reveal.
  const std::size_t n = e.result.steps.size();
  EXPECT_GE(count(svg, "attributeName=\"visibility\""), 2 * n);
  EXPECT_EQ(count(svg, "type=\"translate\""), 2u);  // the guard and the robot
  EXPECT_EQ(count(svg, "attributeName=\"stroke-dashoffset\""), 1u);
  EXPECT_EQ(count(svg, "repeatCount=\"indefinite\""),
            static_cast<std::size_t>(elements["animate"] + elements["animateTransform"]));
  for (std::size_t k = 0; k < n; ++k) {
    EXPECT_NE(svg.find("step " + std::to_string(k + 1) + " / " + std::to_string(n) + ","),
              std::string::npos);
  }
  // Every animation shares one loop, so the picture stays in step.
  const std::vector<std::string> durs = durations(svg);
  ASSERT_FALSE(durs.empty());
  for (const auto& d : durs) EXPECT_EQ(d, durs.front());
  // keyTimes start at 0 and never decrease.
  for (std::size_t p = svg.find("keyTimes=\""); p != std::string::npos;
       p = svg.find("keyTimes=\"", p + 1)) {
    const std::size_t b = p + 10;
    std::istringstream keys(svg.substr(b, svg.find('"', b) - b));
    std::string item;
    double last = -1.0;
    bool first = true;
    while (std::getline(keys, item, ';')) {
      const double v = std::stod(item);
      if (first) {
        EXPECT_EQ(v, 0.0);
      }
      EXPECT_GT(v, last);
      EXPECT_LE(v, 1.0);
      last = v;
      first = false;
    }
  }
  // The graph's edges and the plan are drawn.
  EXPECT_NE(svg.find("stroke=\"#3b7dd8\""), std::string::npos);
  EXPECT_NE(svg.find("stroke=\"#d62728\""), std::string::npos);
}

TEST(EpisodeAnimation, MarksHomotopySwitchesAndCollisions) {
  online::EpisodeResult r = shortEpisode().result;
  ASSERT_GE(r.steps.size(), 3u);
  for (auto& s : r.steps) s.homotopy_switch = false;
  r.steps[2].homotopy_switch = true;
  r.executed_in_collision.assign(r.executed.size(), 0);
  r.executed_in_collision[r.executed.size() / 2] = 1;
  const scene::DynamicScene dyn(shortEpisode().scene, r.run);
  const std::string svg = episodeAnimation(r, dyn);
  EXPECT_EQ(count(svg, "homotopy switch (step 3)"), 1u);
  EXPECT_EQ(count(svg, "fill=\"#e00000\" stroke=\"#600\""), 1u);  // one collision dot
  std::map<std::string, int> elements;
  EXPECT_EQ(checkBalanced(svg, &elements), "");
}

TEST(EpisodeAnimation, MarksFallbackSteps) {
  online::EpisodeResult r = shortEpisode().result;
  ASSERT_GE(r.steps.size(), 3u);
  for (auto& s : r.steps) s.fallback = false;
  r.steps[1].fallback = true;
  r.steps[2].fallback = true;
  r.metrics.fallback_steps = 2;
  const scene::DynamicScene dyn(shortEpisode().scene, r.run);
  const std::string svg = episodeAnimation(r, dyn);
  // One square per fallback step (the legend's is thinner), and the end label's count.
  EXPECT_EQ(count(svg, "stroke=\"#e07b00\" stroke-width=\"2.5\""), 2u);
  EXPECT_EQ(count(svg, ">fallback step</text>"), 1u);  // the legend
  EXPECT_EQ(count(svg, "fallback steps: 2"), 1u);
  std::map<std::string, int> elements;
  EXPECT_EQ(checkBalanced(svg, &elements), "");
}

TEST(EpisodeAnimation, MarksSearchRescues) {
  online::EpisodeResult r = shortEpisode().result;
  ASSERT_GE(r.steps.size(), 3u);
  for (auto& s : r.steps) s.rescued = false;
  r.steps[0].rescued = true;
  r.steps[2].rescued = true;
  r.metrics.rescue_steps = 2;
  const scene::DynamicScene dyn(shortEpisode().scene, r.run);
  const std::string svg = episodeAnimation(r, dyn);
  // One diamond per rescue (the legend's is thinner), the legend entry and the end label.
  EXPECT_EQ(count(svg, "stroke=\"#138d90\" stroke-width=\"2.5\""), 2u);
  EXPECT_EQ(count(svg, ">search rescue</text>"), 1u);
  EXPECT_EQ(count(svg, "search rescues: 2"), 1u);
  std::map<std::string, int> elements;
  EXPECT_EQ(checkBalanced(svg, &elements), "");
}

TEST(EpisodeAnimation, WritesOneFramePerStep) {
  const Episode& e = shortEpisode();
  const scene::DynamicScene dyn(e.scene, e.result.run);
  std::mt19937_64 rng(std::chrono::steady_clock::now().time_since_epoch().count());
  const fs::path dir =
      fs::temp_directory_path() / ("posh_frames_" + std::to_string(rng()) + "/nested");
  const int n = writeEpisodeFrames(e.result, dyn, dir.string());
  ASSERT_EQ(n, static_cast<int>(e.result.steps.size()));
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    (void)entry;
    ++files;
  }
  EXPECT_EQ(files, n);
  for (int k = 0; k < n; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "step_%03d.svg", k);
    std::ifstream f(dir / name);
    ASSERT_TRUE(f) << name;
    std::stringstream ss;
    ss << f.rdbuf();
    const std::string svg = ss.str();
    EXPECT_EQ(svg.rfind("<?xml", 0), 0u) << name;
    std::map<std::string, int> elements;
    EXPECT_EQ(checkBalanced(svg, &elements), "") << name;
    EXPECT_EQ(elements["animate"] + elements["animateTransform"], 0) << name;  // stills
    EXPECT_NE(svg.find("step " + std::to_string(k + 1) + " / "), std::string::npos) << name;
  }
  fs::remove_all(dir.parent_path());
}

TEST(EpisodeAnimation, HandlesAnEpisodeWithoutRecords) {
  online::EpisodeResult r = shortEpisode().result;
  r.steps.clear();
  const scene::DynamicScene dyn(shortEpisode().scene, r.run);
  std::map<std::string, int> elements;
  EXPECT_EQ(checkBalanced(episodeAnimation(r, dyn), &elements), "");
  r.executed.clear();
  r.executed_times.clear();
  r.executed_in_collision.clear();
  EXPECT_EQ(checkBalanced(episodeAnimation(r, dyn), &elements), "");
  const fs::path dir = fs::temp_directory_path() / "posh_frames_empty_episode";
  EXPECT_EQ(writeEpisodeFrames(r, dyn, dir.string()), 0);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace posh::viz
