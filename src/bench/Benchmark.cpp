#include "posh/bench/Benchmark.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <ctime>
#include <exception>
#include <iomanip>
#include <limits>
#include <mutex>
#include <ostream>
#include <set>
#include <sstream>
#include <thread>

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/util/Console.h>

#include "PlannerParams.h"
#include "posh/ompl_bridge/OmplScene.h"
#include "posh/planners/ExplainedPlanner.h"
#include "posh/planners/PlannerRegistry.h"
#include "posh/scene/TrackImport.h"

namespace posh::bench {

namespace {

using Clock = std::chrono::steady_clock;

std::string where(const BenchConfig& config, int line) {
  return (config.file.empty() ? std::string("<config>") : config.file) + ":" +
         std::to_string(line) + ": ";
}

// Applies config settings one by one, so an error names its line.
void applyConfig(ompl::base::Planner& probe, const BenchConfig& config, const Settings& settings,
                 const std::string& section, std::map<std::string, std::string>& applied) {
  for (const auto& [key, setting] : settings) {
    try {
      planners::applyParameters(probe, {{key, setting.value}});
    } catch (const std::invalid_argument& e) {
      throw BenchError(where(config, setting.line) + section + ": " + e.what());
    }
    applied[key] = setting.value;
  }
}

std::string localDateTime() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  std::ostringstream s;
  s << std::put_time(&tm, "%Y-%m-%d %H:%M:%S");
  return s.str();
}

std::string outcome(const online::EpisodeMetrics& m) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(1);
  if (m.success) {
    s << "success";
  } else if (m.collided) {
    s << "collision (" << m.collision_intensity << " %)";
  } else {
    s << "goal missed (" << m.final_goal_distance << " m short)";
  }
  return s.str();
}

double mean(double sum, int n) {
  return n > 0 ? sum / n : 0.0;
}

// Why the episode of run `run` would refuse to start ("" if it would not): the start in
// collision at t = 0, decided by the same validity checker runEpisode asks.
std::string startProblem(const std::shared_ptr<const scene::Scene>& sc, std::uint64_t run) {
  auto dyn = std::make_shared<scene::DynamicScene>(sc, run);
  const auto si = ompl_bridge::makeSpaceInformation(dyn);
  ompl::base::ScopedState<> start(si);
  ompl_bridge::fromPosition(sc->start, sc->dimension(), start.get());
  if (si->isValid(start.get())) return "";
  std::ostringstream s;
  s << "the start is in collision at t = 0 (run " << run << ", clearance " << std::setprecision(3)
    << si->getStateValidityChecker()->clearance(start.get()) << " m, robot radius included)";
  return s.str();
}

// Why `spec`'s planner cannot plan on scenes like `sc` ("" if it can): its setup() on the scene,
// with the column's parameters. Asked once per planner and scene dimension before any episode,
// so a 3D scene given to ORCA is an input error, not a run stopped after its other episodes.
std::string setupProblem(const PlannerSpec& spec, const std::shared_ptr<const scene::Scene>& sc) {
  auto dyn = std::make_shared<scene::DynamicScene>(sc);
  const auto si = ompl_bridge::makeSpaceInformation(dyn);
  ompl::base::PlannerPtr planner = planners::allocatePlanner(spec.planner, si);
  planners::applyParameters(*planner, spec.parameters);
  auto pdef = std::make_shared<ompl::base::ProblemDefinition>(si);
  ompl::base::ScopedState<> start(si), goal(si);
  ompl_bridge::fromPosition(sc->start, sc->dimension(), start.get());
  ompl_bridge::fromPosition(sc->goal, sc->dimension(), goal.get());
  pdef->setStartAndGoalStates(start, goal);
  planner->setProblemDefinition(pdef);
  const auto level = ompl::msg::getLogLevel();
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);  // the reason goes into the error instead
  planner->setup();
  ompl::msg::setLogLevel(level);
  if (planner->isSetup()) return "";
  if (const auto* explained = dynamic_cast<const planners::ExplainedPlanner*>(planner.get())) {
    return explained->setupError();
  }
  return "its setup() failed";
}

}  // namespace

std::vector<PlannerSpec> resolvePlanners(const BenchOptions& options) {
  const BenchConfig& config = options.config;
  if (options.planners.empty()) throw BenchError("no planners selected");
  std::vector<PlannerSpec> specs;
  std::vector<ompl::base::PlannerPtr> probes;
  std::set<std::string> labels;
  for (const auto& label : options.planners) {
    if (!labels.insert(label).second) throw BenchError("planner '" + label + "' given twice");
    PlannerSpec spec;
    spec.label = label;
    const auto section = config.sections.find(label);
    if (section != config.sections.end() && section->second.variant) {
      spec.planner = section->second.planner;
    } else if (detail::isRegisteredPlanner(label)) {
      spec.planner = label;
    } else {
      std::vector<std::string> variants;
      for (const auto& [name, s] : config.sections) {
        if (s.variant) variants.push_back(name);
      }
      throw BenchError("unknown planner '" + label +
                       "'; valid planners: " + detail::join(planners::plannerNames()) +
                       (variants.empty()
                            ? std::string()
                            : "; variants in " + config.file + ": " + detail::join(variants)));
    }
    auto probe = detail::probePlanner(spec.planner);
    spec.graph_planner = detail::isGraphPlanner(spec.planner);
    // shared (graph planners), the base planner's section, the variant's section.
    if (spec.graph_planner) applyConfig(*probe, config, config.shared, "shared", spec.parameters);
    const auto base = config.sections.find(spec.planner);
    if (base != config.sections.end() && !base->second.variant) {
      applyConfig(*probe, config, base->second.parameters, spec.planner, spec.parameters);
    }
    if (section != config.sections.end() && section->second.variant) {
      applyConfig(*probe, config, section->second.parameters, label, spec.parameters);
    }
    specs.push_back(std::move(spec));
    probes.push_back(std::move(probe));
  }
  // Command-line parameters, last.
  for (const auto& [raw_key, value] : options.parameters) {
    const auto dot = raw_key.find('.');
    std::vector<std::size_t> targets;
    std::string key = raw_key;
    if (dot != std::string::npos) {
      const std::string label = raw_key.substr(0, dot);
      key = raw_key.substr(dot + 1);
      for (std::size_t i = 0; i < specs.size(); ++i) {
        if (specs[i].label == label) targets.push_back(i);
      }
      if (targets.empty()) {
        throw BenchError(
            "parameter '" + raw_key + "': '" + label +
            "' is not a selected planner; selected: " + detail::join(options.planners));
      }
      if (!probes[targets[0]]->params().hasParam(key)) {
        throw BenchError("planner " + label + " has no parameter '" + key + "'; its parameters: " +
                         detail::join(detail::parameterNames(specs[targets[0]].planner)));
      }
    } else {
      for (std::size_t i = 0; i < specs.size(); ++i) {
        if (probes[i]->params().hasParam(key)) targets.push_back(i);
      }
      if (targets.empty()) {
        std::string valid;
        for (const auto& spec : specs) {
          valid += "\n  " + spec.label + ": " + detail::join(detail::parameterNames(spec.planner));
        }
        throw BenchError("no selected planner has a parameter '" + key +
                         "'; valid parameters:" + valid);
      }
    }
    for (const std::size_t i : targets) {
      try {
        planners::applyParameters(*probes[i], {{key, value}});
      } catch (const std::invalid_argument& e) {
        throw BenchError(e.what());
      }
      specs[i].parameters[key] = value;
    }
  }
  for (std::size_t i = 0; i < specs.size(); ++i) probes[i]->params().getParams(specs[i].settings);
  return specs;
}

BenchResult runBenchmark(const BenchOptions& options) {
  if (options.scenes.empty()) throw BenchError("no scenes");
  if (options.runs < 1) throw BenchError("runs must be >= 1");
  if (!(options.budget > 0) || !std::isfinite(options.budget)) {
    throw BenchError("budget must be a positive number of seconds");
  }
  if (options.samples_per_step < 1) throw BenchError("samples_per_step must be >= 1");
  if (options.shard_count < 1 || options.shard_index >= options.shard_count) {
    throw BenchError("shard K/N needs 0 <= K < N");
  }
  BenchResult result;
  std::set<std::string> names;
  std::vector<std::shared_ptr<const scene::Scene>> scenes;  // the ones that run
  for (const auto& sc : options.scenes) {
    if (!sc) throw BenchError("null scene");
    if (!names.insert(sc->name).second) {
      throw BenchError("two scenes are named '" + sc->name + "' (" + sc->source_file + ")");
    }
  }
  result.planners = resolvePlanners(options);
  for (const auto& sc : options.scenes) {
    std::string problem;
    for (int r = 0; r < options.runs && problem.empty(); ++r) {
      problem = startProblem(sc, options.first_run + static_cast<std::uint64_t>(r));
    }
    if (!problem.empty()) {
      if (options.strict) throw BenchError("scene " + sc->name + ": " + problem);
      result.skipped.push_back({sc->name, problem});
      if (options.progress) *options.progress << "skipped " << sc->name << ": " << problem << "\n";
      continue;
    }
    result.scenes.push_back(sc->name);
    result.scene_data.push_back(sc);
    scenes.push_back(sc);
  }
  if (scenes.empty()) {
    throw BenchError("every scene was skipped: " + std::to_string(result.skipped.size()) +
                     " start(s) in collision at t = 0");
  }
  {
    std::set<std::pair<std::size_t, int>> asked;  // (planner column, scene dimension)
    for (const auto& sc : scenes) {
      for (std::size_t p = 0; p < result.planners.size(); ++p) {
        if (!asked.insert({p, sc->dimension()}).second) continue;
        const std::string problem = setupProblem(result.planners[p], sc);
        if (!problem.empty()) {
          throw BenchError("planner " + result.planners[p].label + " cannot plan on scene " +
                           sc->name + " (" + std::to_string(sc->dimension()) + "D): " + problem);
        }
      }
    }
  }
  result.runs = options.runs;
  result.first_run = options.first_run;
  result.budget = options.budget;
  result.started = localDateTime();

  const std::size_t n_planners = result.planners.size();
  const std::size_t n_runs = static_cast<std::size_t>(options.runs);
  const std::size_t total = result.scenes.size() * n_planners * n_runs;
  result.episodes.resize(total);
  result.shard_index = options.shard_index;
  result.shard_count = options.shard_count;
  // The shard's work: of the limits (one per (scene, run)) and of the episodes, those whose
  // index is shard_index modulo shard_count. Limits go first in the queue.
  auto inShard = [&](std::size_t n) {
    return n > options.shard_index ? (n - options.shard_index - 1) / options.shard_count + 1 : 0;
  };
  const std::size_t n_limits = options.limit ? result.scenes.size() * n_runs : 0;
  result.limits.resize(n_limits);
  const std::size_t limits_in_shard = inShard(n_limits);
  const std::size_t in_shard = inShard(total);
  const std::size_t tasks = limits_in_shard + in_shard;
  unsigned threads = options.threads;
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  threads = static_cast<unsigned>(std::max<std::size_t>(1, std::min<std::size_t>(threads, tasks)));
  result.threads = threads;

  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::mutex mutex;  // progress output, done count, first error
  std::size_t done = 0;
  std::exception_ptr error;
  const auto start = Clock::now();

  auto worker = [&] {
    while (!failed.load()) {
      const std::size_t task = next.fetch_add(1);
      if (task >= tasks) return;
      if (task < limits_in_shard) {
        const std::size_t limit = options.shard_index + task * options.shard_count;
        const std::size_t run = limit % n_runs, scene = limit / n_runs;
        try {
          result.limits[limit] =
              computeLimit(scenes[scene], options.first_run + run, options.samples_per_step);
        } catch (...) {
          std::lock_guard<std::mutex> lock(mutex);
          if (!error) error = std::current_exception();
          failed = true;
          return;
        }
        continue;
      }
      const std::size_t index =
          options.shard_index + (task - limits_in_shard) * options.shard_count;
      const std::size_t run = index % n_runs;
      const std::size_t planner = (index / n_runs) % n_planners;
      const std::size_t scene = index / (n_runs * n_planners);
      const PlannerSpec& spec = result.planners[planner];
      online::EpisodeOptions eo;
      eo.planner = spec.planner;
      eo.parameters = spec.parameters;
      eo.run = options.first_run + run;
      eo.budget = options.budget;
      eo.samples_per_step = options.samples_per_step;
      eo.record = false;
      EpisodeOutcome& out = result.episodes[index];
      try {
        const auto t0 = Clock::now();
        online::EpisodeResult r = online::runEpisode(scenes[scene], eo);
        out.wall_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
        out.scene = result.scenes[scene];
        out.planner = spec.label;
        out.run = eo.run;
        out.metrics = std::move(r.metrics);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
        failed = true;
        return;
      }
      std::lock_guard<std::mutex> lock(mutex);
      ++done;
      if (options.progress) {
        const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
        std::ostringstream line;
        line << "[" << done << "/" << in_shard << "] " << out.scene << " " << out.planner << " run "
             << eo.run << ": " << outcome(out.metrics) << ", " << std::fixed << std::setprecision(1)
             << elapsed << " s elapsed\n";
        *options.progress << line.str() << std::flush;
      }
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();  // the calling thread works too
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  result.wall_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return result;
}

Aggregate aggregate(const BenchResult& result, std::size_t planner,
                    const std::vector<std::size_t>& scenes, const std::string& scene_label) {
  Aggregate a;
  a.planner = result.planners.at(planner).label;
  a.scene = scene_label;
  double intensity_collided = 0.0, intensity_all = 0.0, distance = 0.0, switches = 0.0;
  double first = 0.0, to_goal = 0.0, clearance = 0.0, infeasible = 0.0, fallback = 0.0,
         rescues = 0.0;
  double steps = 0.0;
  double limit_to_goal = 0.0, ratio = 0.0, limit_ms = 0.0, episode_ms = 0.0;
  int feasible_successes = 0, ratios = 0, limits = 0, undecided = 0;
  std::vector<double> step_times;
  for (const std::size_t s : scenes) {
    for (int r = 0; r < result.runs; ++r) {
      const EpisodeOutcome& e = result.at(s, planner, static_cast<std::size_t>(r));
      const auto& m = e.metrics;
      episode_ms += 1000.0 * e.wall_seconds;
      if (const LimitOutcome* limit = result.limitAt(s, static_cast<std::size_t>(r))) {
        ++limits;
        limit_ms += limit->wall_ms;
        undecided += !limit->feasible && !limit->proven_infeasible ? 1 : 0;
        if (limit->feasible) {
          ++a.feasible_runs;
          limit_to_goal += limit->time_to_goal;
          if (m.success) {
            ++feasible_successes;
            if (limit->time_to_goal > 0 && m.time_to_goal > 0) {
              ratio += m.time_to_goal / limit->time_to_goal;
              ++ratios;
            }
          }
        }
      }
      ++a.runs;
      if (m.success) {
        ++a.successes;
        to_goal += m.time_to_goal;
      }
      if (m.collided) {
        ++a.collided_runs;
        if (m.collided_unseen) ++a.collided_unseen_runs;
        intensity_collided += m.collision_intensity;
      }
      intensity_all += m.collision_intensity;
      distance += m.distance;
      switches += m.homotopy_switches;
      first += m.time_first_ms;
      clearance += m.min_clearance;
      infeasible += m.infeasible_steps;
      fallback += m.fallback_steps;
      rescues += m.rescue_steps;
      steps += m.steps;
      step_times.insert(step_times.end(), m.step_times_ms.begin(), m.step_times_ms.end());
    }
  }
  a.success_rate = a.runs > 0 ? static_cast<double>(a.successes) / a.runs : 0.0;
  a.collision_intensity = mean(intensity_collided, a.collided_runs);
  a.collision_intensity_all = mean(intensity_all, a.runs);
  a.distance = mean(distance, a.runs);
  a.homotopy_switches = mean(switches, a.runs);
  a.time_first_ms = mean(first, a.runs);
  a.time_step_ms = online::percentile(step_times, 0.5);
  a.time_step_p95_ms = online::percentile(step_times, 0.95);
  a.time_to_goal =
      a.successes > 0 ? to_goal / a.successes : std::numeric_limits<double>::quiet_NaN();
  a.min_clearance = mean(clearance, a.runs);
  a.infeasible_steps = mean(infeasible, a.runs);
  a.fallback_steps = mean(fallback, a.runs);
  a.rescue_steps = mean(rescues, a.runs);
  a.steps = mean(steps, a.runs);
  a.episode_ms = mean(episode_ms, a.runs);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (limits > 0) {
    a.feasible_rate = static_cast<double>(a.feasible_runs) / limits;
    a.limit_undecided_rate = static_cast<double>(undecided) / limits;
    a.limit_ms = limit_ms / limits;
    a.limit_time_to_goal = a.feasible_runs > 0 ? limit_to_goal / a.feasible_runs : nan;
    a.success_among_feasible =
        a.feasible_runs > 0 ? static_cast<double>(feasible_successes) / a.feasible_runs : nan;
    a.time_to_goal_ratio = ratios > 0 ? ratio / ratios : nan;
  } else {
    a.feasible_rate = a.limit_time_to_goal = a.success_among_feasible = nan;
    a.limit_undecided_rate = nan;
    a.time_to_goal_ratio = a.limit_ms = nan;
  }
  return a;
}

std::vector<Aggregate> perScene(const BenchResult& result) {
  std::vector<Aggregate> out;
  for (std::size_t s = 0; s < result.scenes.size(); ++s) {
    for (std::size_t p = 0; p < result.planners.size(); ++p) {
      out.push_back(aggregate(result, p, {s}, result.scenes[s]));
    }
  }
  return out;
}

std::vector<Aggregate> totals(const BenchResult& result) {
  std::vector<std::size_t> all(result.scenes.size());
  for (std::size_t s = 0; s < all.size(); ++s) all[s] = s;
  std::vector<Aggregate> out;
  for (std::size_t p = 0; p < result.planners.size(); ++p) {
    out.push_back(aggregate(result, p, all, "all"));
  }
  return out;
}

std::string sceneSet(const std::string& scene_name) {
  // Generated families (posh scene forest|passage|crossing) are pooled per family.
  for (const char* family : {"forest", "passage", "crossing"}) {
    const std::string prefix = std::string(family) + "_";
    if (scene_name.rfind(prefix, 0) == 0) return family;
  }
  // Time windows of one recording (posh bench --windows) form one family.
  const std::string family = scene::trackWindowFamily(scene_name);
  return family.empty() ? scene_name : family;
}

}  // namespace posh::bench
