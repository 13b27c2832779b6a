// The graph planners' parameter table (posh/graph/PlannerParameters.h): strict parsing, ranges
// that accept their defaults, messages that name the parameter and its range, the graph's
// constructor checks, and the README table generated from it.
#include <gtest/gtest.h>

#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "posh/distance/DistanceSource.h"
#include "posh/graph/PlannerParameters.h"
#include "posh/graph/TrajectoryGraph.h"

namespace {

using posh::graph::checkPlannerSettings;
using posh::graph::findPlannerParameter;
using posh::graph::plannerParameters;
using posh::graph::PlannerSettings;
using posh::graph::setPlannerParameter;

TEST(PlannerParameters, EveryRowAcceptsItsDefault) {
  ASSERT_GE(plannerParameters().size(), 20u);
  PlannerSettings defaults;
  EXPECT_EQ(checkPlannerSettings(defaults), "");
  for (const auto& p : plannerParameters()) {
    PlannerSettings s;
    EXPECT_EQ(p.set(s, p.defaultValue()), "") << p.name();
    EXPECT_EQ(p.get(s), p.defaultValue()) << p.name();
    EXPECT_FALSE(p.description().empty()) << p.name();
    EXPECT_FALSE(p.rangeText().empty()) << p.name();
  }
}

TEST(PlannerParameters, NamesAreUnique) {
  for (const auto& p : plannerParameters()) {
    EXPECT_EQ(findPlannerParameter(p.name()), &p) << p.name();
  }
}

// The one place automatic values and derived settings are resolved: each against the value
// the parameter's description promises.
TEST(PlannerParameters, ResolvedSettingsFollowTheParametersAndTheWorld) {
  using posh::graph::PlanningWorld;
  using posh::graph::resolveGraphSettings;
  PlannerSettings s;
  PlanningWorld none;  // nothing known of a scene
  auto g = resolveGraphSettings(s, none);
  EXPECT_EQ(g.support_states, posh::graph::kFallbackSupportStates);
  EXPECT_DOUBLE_EQ(g.dt, posh::graph::kFallbackTotalTime / posh::graph::kFallbackSupportStates);
  // The graph's own defaults agree with the planner's automatic values.
  EXPECT_EQ(g.support_states, posh::graph::TrajectoryGraphSettings{}.support_states);
  EXPECT_DOUBLE_EQ(g.dt, posh::graph::TrajectoryGraphSettings{}.dt);
  PlanningWorld scene;
  scene.horizon_duration = 30.0;
  scene.horizon_layers = 60;
  scene.robot_radius = 0.3;
  scene.robot_max_speed = 1.5;
  scene.obstacles = 7;
  scene.lower = {-1, -2, -3};
  scene.upper = {4, 5, 6};
  g = resolveGraphSettings(s, scene);
  EXPECT_EQ(g.support_states, 60);
  EXPECT_DOUBLE_EQ(g.dt, 0.5);
  EXPECT_EQ(g.robot_radius, 0.3);
  EXPECT_EQ(g.max_speed, 1.5);
  EXPECT_EQ(g.max_obstacles, 7);
  EXPECT_EQ(g.lower, Eigen::Vector3d(-1, -2, -3));
  EXPECT_EQ(g.upper, Eigen::Vector3d(4, 5, 6));
  EXPECT_TRUE(g.time_aware);  // constant_velocity by default
  // Explicit values win over the scene's.
  ASSERT_EQ(setPlannerParameter(s, "support_states", "10"), "");
  ASSERT_EQ(setPlannerParameter(s, "total_time", "4"), "");
  ASSERT_EQ(setPlannerParameter(s, "max_speed", "0.5"), "");
  g = resolveGraphSettings(s, scene);
  EXPECT_EQ(g.support_states, 10);
  EXPECT_DOUBLE_EQ(g.dt, 0.4);
  EXPECT_EQ(g.max_speed, 0.5);
  // A source without a clock is read now, whatever the prediction.
  scene.knows_time = false;
  EXPECT_FALSE(resolveGraphSettings(s, scene).time_aware);
}

// Which planner declares which parameter follows from its features, and GPMP2's one chain from
// its kind.
TEST(PlannerParameters, PlannerKindsDeclareWhatTheyUse) {
  using posh::graph::graphPlannerKind;
  const auto& posh_kind = graphPlannerKind("POSH");
  const auto& gpmp2 = graphPlannerKind("GPMP2");
  const auto& gpmp_graph = graphPlannerKind("GPMPGraph");
  EXPECT_THROW(graphPlannerKind("RRTConnect"), std::invalid_argument);
  const auto* keep = posh::graph::findPlannerParameter("keep_classes");
  const auto* chains = posh::graph::findPlannerParameter("chains");
  const auto* qc = posh::graph::findPlannerParameter("qc");
  ASSERT_TRUE(keep && chains && qc);
  EXPECT_TRUE(keep->appliesTo(posh_kind));
  EXPECT_FALSE(keep->appliesTo(gpmp_graph));  // its graph is one path after the first solve
  EXPECT_FALSE(keep->appliesTo(gpmp2));
  EXPECT_TRUE(chains->appliesTo(gpmp_graph));
  EXPECT_FALSE(chains->appliesTo(gpmp2));
  EXPECT_TRUE(qc->appliesTo(gpmp2));
  EXPECT_EQ(keep->plannersText(), "POSH");
  EXPECT_EQ(chains->plannersText(), "POSH and GPMPGraph");
  EXPECT_EQ(qc->plannersText(), "");
  EXPECT_EQ(posh::graph::defaultPlannerSettings(gpmp2).graph.chains, 1);
  EXPECT_EQ(posh::graph::defaultPlannerSettings(posh_kind).graph.chains,
            PlannerSettings{}.graph.chains);
}

TEST(PlannerParameters, ValuesAreStoredInTheSettings) {
  PlannerSettings s;
  EXPECT_EQ(setPlannerParameter(s, "chains", "6"), "");
  EXPECT_EQ(s.graph.chains, 6);
  EXPECT_EQ(setPlannerParameter(s, "interconnect_noise", "1000"), "");
  EXPECT_EQ(s.graph.interconnect_noise, 1000.0);
  EXPECT_EQ(setPlannerParameter(s, "prediction", "constant_velocity"), "");
  EXPECT_EQ(s.prediction, 1);
  EXPECT_TRUE(posh::graph::resolveGraphSettings(s, {}).time_aware);
  EXPECT_EQ(setPlannerParameter(s, "prediction", "none"), "");
  EXPECT_EQ(s.prediction, 0);
  EXPECT_FALSE(posh::graph::resolveGraphSettings(s, {}).time_aware);
  EXPECT_EQ(setPlannerParameter(s, "linear_solver", "cholmod"), "");
  EXPECT_EQ(s.graph.lm.linear_solver, "cholmod");
  EXPECT_EQ(setPlannerParameter(s, "lm_lambda_initial", "1e-3"), "");
  EXPECT_EQ(s.graph.lm.lambda_initial, 1e-3);
  EXPECT_EQ(s.graph.lm.lambda_min, 1e-3);  // the floor follows the start value
  EXPECT_EQ(s.graph.lm.lambda_policy, posh::solver::LambdaPolicy::Fixed);
  EXPECT_EQ(setPlannerParameter(s, "lm_lambda_policy", "gain_ratio"), "");
  EXPECT_EQ(s.graph.lm.lambda_policy, posh::solver::LambdaPolicy::GainRatio);
  EXPECT_EQ(setPlannerParameter(s, "lm_lambda_policy", "rejected_floor"), "");
  EXPECT_EQ(s.graph.lm.lambda_policy, posh::solver::LambdaPolicy::RejectedFloor);
  EXPECT_EQ(setPlannerParameter(s, "lm_lambda_policy", "nielsen"), "");
  EXPECT_EQ(s.graph.lm.lambda_policy, posh::solver::LambdaPolicy::Nielsen);
  EXPECT_NE(setPlannerParameter(s, "lm_lambda_policy", "fast"), "");
  EXPECT_EQ(s.graph.lm.lambda_policy, posh::solver::LambdaPolicy::Nielsen);
  EXPECT_FALSE(s.graph.warm_damping);
  EXPECT_EQ(setPlannerParameter(s, "lm_warm_damping", "1"), "");
  EXPECT_TRUE(s.graph.warm_damping);
  EXPECT_EQ(setPlannerParameter(s, "support_states", "0"), "");  // 0 = auto
  EXPECT_EQ(setPlannerParameter(s, "total_time", "0"), "");
  EXPECT_EQ(setPlannerParameter(s, "chains", "1e1"), "");  // an integral real is an integer
  EXPECT_EQ(s.graph.chains, 10);
  EXPECT_EQ(setPlannerParameter(s, "qc", "+2.5"), "");
  EXPECT_EQ(s.graph.qc, 2.5);
}

// Each bad value of issue 14 (and a few more) is rejected, leaves the value unchanged and says
// which parameter and which range.
TEST(PlannerParameters, BadValuesAreRejectedWithNameAndRange) {
  struct Case {
    const char* name;
    const char* value;
    const char* range;
  };
  const Case cases[] = {
      {"chains", "1e9", "[1, 64]"},
      {"chains", "2.7", "[1, 64]"},
      {"chains", "4abc", "[1, 64]"},
      {"chains", "", "[1, 64]"},
      {"chains", " 4", "[1, 64]"},
      {"chains", "65", "[1, 64]"},
      {"chains", "0", "[1, 64]"},
      {"chains", "99999999999999999999", "[1, 64]"},
      {"qc", "nan", "[1e-06, 1000000]"},
      {"qc", "inf", "[1e-06, 1000000]"},
      {"qc", "-inf", "[1e-06, 1000000]"},
      {"qc", "1e400", "[1e-06, 1000000]"},
      {"qc", "0", "[1e-06, 1000000]"},
      {"total_time", "inf", "0 (auto) or [0.01, 3600]"},
      {"total_time", "1e300", "0 (auto) or [0.01, 3600]"},
      {"total_time", "-1", "0 (auto) or [0.01, 3600]"},
      {"support_states", "1", "0 (auto) or [2, 10000]"},
      {"prediction", "2", "none | constant_velocity | oracle"},
      {"prediction", "yes", "none | constant_velocity | oracle"},
      {"linear_solver", "magic", "block_cholesky"},
      {"check_inter", "101", "[0, 100]"},
      {"interconnect_ratio", "1.5", "[0, 1]"},
      {"lm_replan_relative_tolerance", "-1", "[0, 1]"},
  };
  for (const auto& c : cases) {
    PlannerSettings s;
    const std::string before = findPlannerParameter(c.name)->get(s);
    const std::string error = setPlannerParameter(s, c.name, c.value);
    SCOPED_TRACE(std::string(c.name) + "=" + c.value + ": " + error);
    ASSERT_FALSE(error.empty());
    EXPECT_EQ(error.rfind(std::string(c.name) + ":", 0), 0u);
    EXPECT_NE(error.find(c.range), std::string::npos);
    EXPECT_EQ(findPlannerParameter(c.name)->get(s), before);
  }
  PlannerSettings s;
  EXPECT_NE(setPlannerParameter(s, "frobnicate", "1").find("chains"), std::string::npos);
}

TEST(PlannerParameters, TypedSettersCheckTheSameRanges) {
  PlannerSettings s;
  const auto& chains = *findPlannerParameter("chains");
  EXPECT_EQ(chains.setInteger(s, 64), "");
  EXPECT_NE(chains.setInteger(s, 65), "");
  const auto& qc = *findPlannerParameter("qc");
  EXPECT_NE(qc.setReal(s, std::numeric_limits<double>::quiet_NaN()).find("qc:"), std::string::npos);
  EXPECT_NE(qc.setReal(s, std::numeric_limits<double>::infinity()), "");
  EXPECT_NE(chains.setReal(s, 2.0), "");  // wrong type
}

TEST(PlannerParameters, OmplRangesMatchTheAcceptedRanges) {
  EXPECT_EQ(findPlannerParameter("chains")->omplRange(), "1:64");
  EXPECT_EQ(findPlannerParameter("check_inter")->omplRange(), "0:100");
  EXPECT_EQ(findPlannerParameter("support_states")->omplRange(), "0:10000");
  EXPECT_EQ(findPlannerParameter("prediction")->omplRange(), "none,constant_velocity,oracle");
  EXPECT_EQ(findPlannerParameter("interconnect_ratio")->omplRange(), "0:0.25:1");
  // Every numeric suggestion's ends are accepted values.
  for (const auto& p : plannerParameters()) {
    if (p.type() != posh::graph::ParameterType::Integer &&
        p.type() != posh::graph::ParameterType::Real)
      continue;
    const std::string r = p.omplRange();
    const std::string lo = r.substr(0, r.find(':'));
    const std::string hi = r.substr(r.rfind(':') + 1);
    PlannerSettings s;
    EXPECT_EQ(p.set(s, lo), "") << p.name() << " " << r;
    EXPECT_EQ(p.set(s, hi), "") << p.name() << " " << r;
  }
}

// The graph checks its settings with the same table.
TEST(PlannerParameters, TrajectoryGraphUsesTheTableRanges) {
  struct NoDistance : posh::distance::DistanceSource {
    void distances(const Eigen::Vector3d&, double, double,
                   std::vector<posh::distance::ObstacleDistance>& out) const override {
      out.clear();
    }
    double minDistance(const Eigen::Vector3d&, double,
                       posh::distance::ObstacleDistance*) const override {
      return std::numeric_limits<double>::infinity();
    }
    int dimension() const override { return 2; }
  };
  NoDistance source;
  posh::graph::TrajectoryGraphSettings ok;
  EXPECT_NO_THROW(posh::graph::TrajectoryGraph(ok, 2, &source));
  auto bad = ok;
  bad.chains = 65;
  try {
    posh::graph::TrajectoryGraph g(bad, 2, &source);
    FAIL() << "chains = 65 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("chains: '65' is out of range"), std::string::npos)
        << e.what();
  }
  bad = ok;
  bad.interconnect_noise = 0.0;
  EXPECT_THROW(posh::graph::TrajectoryGraph(bad, 2, &source), std::invalid_argument);
  bad = ok;
  bad.lm.linear_solver = "magic";
  EXPECT_THROW(posh::graph::TrajectoryGraph(bad, 2, &source), std::invalid_argument);
}

// README.md holds the generated table between its markers; regenerate it with
// `posh params --markdown` when this fails.
TEST(PlannerParameters, ReadmeTableIsGenerated) {
  std::ifstream in(std::string(POSH_SOURCE_DIR) + "/README.md");
  ASSERT_TRUE(in) << "cannot read README.md";
  std::stringstream text;
  text << in.rdbuf();
  const std::string readme = text.str();
  const std::string begin = "<!-- params:begin -->\n";
  const std::string end = "<!-- params:end -->";
  const auto b = readme.find(begin);
  const auto e = readme.find(end);
  ASSERT_NE(b, std::string::npos) << "README.md has no " << begin;
  ASSERT_NE(e, std::string::npos) << "README.md has no " << end;
  ASSERT_LT(b, e);
  const std::string block = readme.substr(b + begin.size(), e - b - begin.size());
  EXPECT_EQ(block, posh::graph::plannerParametersMarkdown())
      << "regenerate the block with: build/posh params --markdown";
}

}  // namespace
