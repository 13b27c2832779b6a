// posh run SCENE --planner NAME [--seed S] [--set key=value ...] [--json FILE] [--svg FILE]
#include <iomanip>
#include <iostream>

#include <ompl/util/Console.h>

#include "CliUtil.h"
#include "Commands.h"
#include "posh/online/Episode.h"
#include "posh/scene/SceneLoader.h"
#include "posh/util/JsonWriter.h"
#include "posh/viz/EpisodeAnimation.h"

namespace posh::apps {

namespace {

const char* kRunUsage =
    "usage: posh run SCENE [--planner NAME] [--seed S] [--set key=value ...] [--budget SECONDS]\n"
    "                [--json FILE] [--svg FILE] [--frames DIR] [--verbose]\n"
    "  One online episode: replans every control step among the moving obstacles under the\n"
    "  scene's noise, then prints the metrics. --seed is the Monte-Carlo run index (obstacle\n"
    "  motion and noise); --budget the planning time per step (default 0.5 s).\n"
    "exit codes: 0 episode ran (see 'success'), 2 invalid input\n";

void writeJson(const std::string& file, const online::EpisodeResult& r) {
  const auto& m = r.metrics;
  util::JsonWriter j;
  j.beginObject();
  j.key("scene").value(r.scene);
  j.key("planner").value(r.planner);
  j.key("run").value(static_cast<std::int64_t>(r.run));
  j.key("success").value(m.success);
  j.key("collided").value(m.collided);
  j.key("reached_goal").value(m.reached_goal);
  j.key("collision_intensity").value(m.collision_intensity);
  j.key("distance").value(m.distance);
  j.key("homotopy_switches").value(m.homotopy_switches);
  j.key("time_first_ms").value(m.time_first_ms);
  j.key("time_step_ms").value(m.time_step_median_ms);
  j.key("time_step_p95_ms").value(m.time_step_p95_ms);
  j.key("time_to_goal").value(m.time_to_goal);
  j.key("min_clearance").value(m.min_clearance);
  j.key("infeasible_steps").value(m.infeasible_steps);
  j.key("fallback_steps").value(m.fallback_steps);
  j.key("steps").value(m.steps);
  j.key("final_goal_distance").value(m.final_goal_distance);
  j.key("trajectory").beginArray();
  for (std::size_t i = 0; i < r.executed.size(); ++i) {
    j.beginArray().value(r.executed_times[i]);
    for (int k = 0; k < 3; ++k) j.value(r.executed[i][k]);
    j.value(static_cast<bool>(r.executed_in_collision[i])).endArray();
  }
  j.endArray();
  j.key("steps_detail").beginArray();
  for (const auto& s : r.steps) {
    j.beginObject();
    j.key("time").value(s.time);
    j.key("compute_ms").value(s.compute_ms);
    j.key("plan_feasible").value(s.plan_feasible);
    j.key("signature").value(s.signature);
    j.key("homotopy_switch").value(s.homotopy_switch);
    j.key("classes").value(s.classes);
    j.key("classes_available").value(s.classes_available);
    j.key("chains_grown").value(s.chains_grown);
    j.endObject();
  }
  j.endArray();
  j.endObject();
  writeFile(file, j.str() + "\n");
}

}  // namespace

int runCommand(const Args& args) {
  if (!args.empty() && (args[0] == "--help" || args[0] == "-h")) {
    std::cout << kRunUsage;
    return 0;
  }
  std::string scene_file, json, svg, frames;
  bool verbose = false;
  online::EpisodeOptions options;
  try {
    ArgParser()
        .flag("--verbose", verbose)
        .positional([&scene_file](const std::string& a) {
          if (!scene_file.empty()) throw UsageError("run takes one SCENE");
          scene_file = a;
        })
        .option("--planner", options.planner)
        .option("--seed", options.run)
        .option("--set",
                [&options](const std::string& v) {
                  options.parameters.insert(parseAssignment("--set", v));
                })
        .option("--budget",
                [&options](const std::string& v) { options.budget = parseSeconds("--budget", v); })
        .option("--json", json)
        .option("--svg", svg)
        .option("--frames", frames)
        .parse(args);
    if (scene_file.empty()) throw UsageError("run needs a SCENE file");
    requireOutputFolder(json);
    requireOutputFolder(svg);
  } catch (const UsageError& e) {
    std::cerr << "posh run: " << e.what() << "\n" << kRunUsage;
    return 2;
  }
  std::shared_ptr<const scene::Scene> sc;
  try {
    sc = std::make_shared<const scene::Scene>(scene::loadScene(scene_file));
  } catch (const scene::SceneError& e) {
    std::cerr << "error " << e.what() << "\n";
    return 2;
  }
  ompl::msg::setLogLevel(verbose ? ompl::msg::LOG_INFO : ompl::msg::LOG_ERROR);
  options.record = !svg.empty() || !frames.empty() || !json.empty();
  online::EpisodeResult r;
  try {
    r = online::runEpisode(sc, options);
  } catch (const std::invalid_argument& e) {
    std::cerr << "posh run: " << e.what() << "\n";
    return 2;
  }
  const auto& m = r.metrics;
  std::cout << std::fixed << std::setprecision(3) << "scene:               " << r.scene << " (run "
            << r.run << ")\n"
            << "planner:             " << r.planner << "\n"
            << "success:             " << (m.success ? "yes" : "no") << "\n"
            << "collision_intensity: " << m.collision_intensity << " %\n"
            << "distance:            " << m.distance << " m\n"
            << "homotopy_switches:   " << m.homotopy_switches << "\n"
            << "time_first_ms:       " << m.time_first_ms << "\n"
            << "time_step_ms:        " << m.time_step_median_ms << " (median), "
            << m.time_step_p95_ms << " (p95)\n"
            << "time_to_goal:        "
            << (m.time_to_goal >= 0 ? std::to_string(m.time_to_goal) + " s" : "not reached") << "\n"
            << "min_clearance:       " << m.min_clearance << " m\n"
            << "infeasible_steps:    " << m.infeasible_steps << " of " << m.steps << "\n"
            << "final_goal_distance: " << m.final_goal_distance << " m\n";
  if (!json.empty()) {
    writeJson(json, r);
    std::cout << "json:                " << json << "\n";
  }
  if (!svg.empty() || !frames.empty()) {
    scene::DynamicScene dyn(sc, options.run);
    viz::AnimationOptions anim;
    anim.title = r.scene + " - " + r.planner + " (run " + std::to_string(r.run) + ")";
    if (!svg.empty()) {
      writeFile(svg, viz::episodeAnimation(r, dyn, anim));
      std::cout << "svg:                 " << svg << "\n";
    }
    if (!frames.empty()) {
      const int n = viz::writeEpisodeFrames(r, dyn, frames, anim);
      std::cout << "frames:              " << n << " files in " << frames << "\n";
    }
  }
  return 0;
}

}  // namespace posh::apps
