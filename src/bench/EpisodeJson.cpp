#include "posh/bench/EpisodeJson.h"

#include "posh/util/JsonWriter.h"

namespace posh::bench {

std::string episodeJson(const online::EpisodeResult& r) {
  const auto& m = r.metrics;
  util::JsonWriter j;
  j.beginObject();
  j.key("scene").value(r.scene);
  j.key("planner").value(r.planner);
  j.key("run").value(static_cast<std::int64_t>(r.run));
  j.key("success").value(m.success);
  j.key("collided").value(m.collided);
  j.key("collided_unseen").value(m.collided_unseen);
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
  j.key("rescue_steps").value(m.rescue_steps);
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
    j.key("fallback").value(s.fallback);
    j.key("rescued").value(s.rescued);
    j.key("signature").value(s.signature);
    j.key("homotopy_switch").value(s.homotopy_switch);
    j.key("classes").value(s.classes);
    j.key("classes_available").value(s.classes_available);
    j.key("chains_grown").value(s.chains_grown);
    j.endObject();
  }
  j.endArray();
  j.endObject();
  return j.str() + "\n";
}

}  // namespace posh::bench
