// The graph planners' parameters through OMPL and through posh's own API: declared from the
// table, strictly parsed on every path, with the reason of a rejection available.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/util/Console.h>

#include "posh/bench/BenchConfig.h"
#include "posh/graph/PlannerParameters.h"
#include "posh/planners/GraphPlanner.h"
#include "posh/planners/PlannerRegistry.h"

namespace {

namespace ob = ompl::base;
using posh::graph::plannerParameters;

ob::PlannerPtr makePlanner(const std::string& name) {
  auto space = std::make_shared<ob::RealVectorStateSpace>(2);
  space->setBounds(0.0, 10.0);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  return posh::planners::allocatePlanner(name, si);
}

posh::planners::GraphPlanner& asGraph(const ob::PlannerPtr& p) {
  return dynamic_cast<posh::planners::GraphPlanner&>(*p);
}

TEST(GraphPlannerParameters, DeclaredFromTheTable) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  for (const std::string name : {"POSH", "GPMP2", "GPMPGraph"}) {
    SCOPED_TRACE(name);
    auto planner = makePlanner(name);
    std::map<std::string, std::string> values;
    planner->params().getParams(values);
    std::size_t expected = 0;
    for (const auto& p : plannerParameters()) {
      const bool declared = p.appliesTo(posh::graph::graphPlannerKind(name));
      expected += declared;
      ASSERT_EQ(planner->params().hasParam(p.name()), declared) << p.name();
      if (!declared) continue;
      EXPECT_EQ(values[p.name()], p.defaultValue()) << p.name();
      EXPECT_EQ(planner->params()[p.name()].getRangeSuggestion(), p.omplRange()) << p.name();
    }
    EXPECT_EQ(values.size(), expected);
  }
}

// A value read through getParam reads back as the same double (OMPL's own formatting of
// doubles keeps 6 digits, so 1/3 would not).
TEST(GraphPlannerParameters, RealsRoundTripThroughText) {
  auto planner = makePlanner("POSH");
  auto& params = planner->params();
  for (double v : {0.5, 1e-5, 0.1, 100.0, 1000.0, 1.0 / 3.0, 0.1 + 0.2, 2.5e-3, 1e6}) {
    ASSERT_TRUE(params.setParam("qc", posh::graph::formatReal(v))) << v;
    EXPECT_EQ(asGraph(planner).settings().graph.qc, v);
    const std::string text = params["qc"].getValue();
    ASSERT_TRUE(params.setParam("qc", text)) << text;
    EXPECT_EQ(asGraph(planner).settings().graph.qc, v) << text;
  }
  EXPECT_EQ(posh::graph::formatReal(0.1), "0.1");
  EXPECT_EQ(posh::graph::formatReal(1e-5), "1e-05");
  EXPECT_EQ(posh::graph::formatReal(1000.0), "1000");
}

TEST(GraphPlannerParameters, OmplSetParamIsStrict) {
  auto planner = makePlanner("POSH");
  auto& params = planner->params();
  ASSERT_TRUE(params.setParam("chains", "6"));
  for (const char* bad : {"1e9", "2.7", "4abc", "65", ""}) {
    EXPECT_FALSE(params.setParam("chains", bad)) << bad;
    EXPECT_EQ(asGraph(planner).settings().graph.chains, 6) << bad;
  }
  for (const char* bad : {"nan", "inf", "1e400", "0"}) EXPECT_FALSE(params.setParam("qc", bad));
  EXPECT_FALSE(params.setParam("total_time", "inf"));
  EXPECT_FALSE(params.setParam("total_time", "1e300"));
  EXPECT_FALSE(params.setParam("prediction", "2"));
  EXPECT_TRUE(params.setParam("prediction", "oracle"));
  EXPECT_EQ(asGraph(planner).prediction(), posh::planners::Prediction::Oracle);
  EXPECT_TRUE(params.setParam("interconnect_noise", "1000"));
  EXPECT_EQ(asGraph(planner).settings().graph.interconnect_noise, 1000.0);
}

TEST(GraphPlannerParameters, SetParameterReturnsTheReason) {
  auto planner = makePlanner("POSH");
  auto& g = asGraph(planner);
  EXPECT_EQ(g.setParameter("chains", "8"), "");
  EXPECT_EQ(g.getParameter("chains"), "8");
  const std::string error = g.setParameter("chains", "2.7");
  EXPECT_NE(error.find("chains: '2.7' is not an integer"), std::string::npos) << error;
  EXPECT_NE(error.find("[1, 64]"), std::string::npos) << error;
  EXPECT_NE(g.setParameter("qc", "nan").find("qc: 'nan'"), std::string::npos);
  EXPECT_NE(g.setParameter("seed_planner", "Nope").find("seed_planner"), std::string::npos);
  EXPECT_EQ(g.setParameter("seed_planner", "RRTConnect"), "");
  EXPECT_NE(g.setParameter("nope", "1").find("has no parameter 'nope'"), std::string::npos);
  auto gpmp2 = makePlanner("GPMP2");
  EXPECT_NE(asGraph(gpmp2).setParameter("chains", "1").find("has no parameter"), std::string::npos);
}

// Declared only where they do something: class keeping needs a graph kept online (POSH),
// chains need several (not GPMP2).
TEST(GraphPlannerParameters, NoPlannerDeclaresAParameterThatDoesNothingThere) {
  EXPECT_TRUE(makePlanner("POSH")->params().hasParam("keep_classes"));
  EXPECT_TRUE(makePlanner("POSH")->params().hasParam("regrow_period"));
  EXPECT_FALSE(makePlanner("GPMPGraph")->params().hasParam("keep_classes"));
  EXPECT_FALSE(makePlanner("GPMPGraph")->params().hasParam("regrow_period"));
  EXPECT_TRUE(makePlanner("GPMPGraph")->params().hasParam("chains"));
  EXPECT_FALSE(makePlanner("GPMP2")->params().hasParam("chains"));
  EXPECT_EQ(asGraph(makePlanner("GPMP2")).settings().graph.chains, 1);
}

TEST(GraphPlannerParameters, ApplyParametersCarriesTheReason) {
  auto planner = makePlanner("GPMPGraph");
  try {
    posh::planners::applyParameters(*planner, {{"chains", "4abc"}});
    FAIL() << "chains=4abc accepted";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("GPMPGraph"), std::string::npos) << what;
    EXPECT_NE(what.find("chains: '4abc' is not a number"), std::string::npos) << what;
  }
}

// Every value the committed benchmark configuration sets is inside its parameter's range.
TEST(GraphPlannerParameters, CommittedConfigValuesAreAccepted) {
  const auto config =
      posh::bench::loadBenchConfig(std::string(POSH_SOURCE_DIR) + "/config/bench.yaml");
  int checked = 0;
  auto check = [&](const posh::bench::Settings& settings, const std::string& where) {
    for (const auto& [key, setting] : settings) {
      const auto* spec = posh::graph::findPlannerParameter(key);
      ASSERT_NE(spec, nullptr) << where << "." << key;
      posh::graph::PlannerSettings s;
      EXPECT_EQ(spec->set(s, setting.value), "") << where << "." << key;
      ++checked;
    }
  };
  check(config.shared, "shared");
  for (const auto& [name, section] : config.sections) check(section.parameters, name);
  EXPECT_GE(checked, 8);
}

// The committed benchmark configuration sets the graph planners' defaults, not other values:
// `posh run`, `posh plan` and `posh bench` then plan alike. Its shared section and the entries
// of the planners themselves (POSH, GPMP2, GPMPGraph; not the variants) must hold exactly the
// defaults of the parameter table.
TEST(GraphPlannerParameters, CommittedConfigHoldsThePlannerDefaults) {
  const auto config =
      posh::bench::loadBenchConfig(std::string(POSH_SOURCE_DIR) + "/config/bench.yaml");
  const posh::graph::PlannerSettings defaults;
  int checked = 0;
  auto check = [&](const posh::bench::Settings& settings, const std::string& where) {
    for (const auto& [key, setting] : settings) {
      const auto* spec = posh::graph::findPlannerParameter(key);
      ASSERT_NE(spec, nullptr) << where << "." << key;
      posh::graph::PlannerSettings s;
      ASSERT_EQ(spec->set(s, setting.value), "") << where << "." << key;
      EXPECT_EQ(spec->get(s), spec->get(defaults))
          << "config/bench.yaml:" << setting.line << ": " << where << "." << key
          << " differs from the planner default";
      ++checked;
    }
  };
  check(config.shared, "shared");
  for (const char* planner : {"POSH", "GPMP2", "GPMPGraph"}) {
    const auto it = config.sections.find(planner);
    if (it != config.sections.end()) check(it->second.parameters, planner);
  }
  EXPECT_GE(checked, 3);
}

// The --set path of the CLI reports the reason and exits 2.
int runPosh(const std::string& arguments, std::string* output) {
  const std::string out = "/tmp/posh_params_cli_" + std::to_string(::getpid());
  const std::string cmd = std::string("cd ") + POSH_SOURCE_DIR + " && " + POSH_CLI + " " +
                          arguments + " > " + out + " 2>&1";
  const int status = std::system(cmd.c_str());
  std::ifstream in(out);
  std::ostringstream s;
  s << in.rdbuf();
  *output = s.str();
  std::remove(out.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(GraphPlannerParameters, CliSetReportsTheReason) {
  std::string out;
  EXPECT_EQ(runPosh("plan scenes/narrow_passage.yaml --planner POSH --set chains=1e9", &out), 2);
  EXPECT_NE(out.find("chains: '1e9' is out of range"), std::string::npos) << out;
  EXPECT_EQ(runPosh("run scenes/narrow_passage.yaml --planner POSH --set prediction=2", &out), 2);
  EXPECT_NE(out.find("prediction: '2' is not a valid value"), std::string::npos) << out;
  EXPECT_EQ(runPosh("bench --runs 1 --set qc=inf", &out), 2);
  EXPECT_NE(out.find("qc: 'inf' is not a finite number"), std::string::npos) << out;
  EXPECT_EQ(runPosh("params --markdown", &out), 0);
  EXPECT_EQ(out, posh::graph::plannerParametersMarkdown());
}

}  // namespace
