// POSH and GPMPGraph through OMPL: the planner protocol of OMPL's own planner tests, online
// replanning through the ProblemDefinition, any kind of validity checker, selection by name.
#include <gtest/gtest.h>

#include <vector>

#include <chrono>
#include <cmath>
#include <functional>
#include <set>
#include <string>

#include <ompl/base/PlannerData.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/util/Console.h>

#include "PlannerTestUtil.h"
#include "TestTime.h"
#include "posh/graph/SpaceTimeSeeder.h"
#include "posh/planners/GraphPlanner.h"
#include "posh/planners/PlannerRegistry.h"

namespace ob = ompl::base;
namespace og = ompl::geometric;
using posh::planners::GraphPlanner;
using posh::scene::DynamicScene;
using posh::scene::Scene;
using posh::scene::Vec3;
using posh::testing::loadCommittedScene;
using posh::testing::makeProblem;
using posh::testing::minClearance;

namespace {

struct PlannerFixture {
  std::shared_ptr<DynamicScene> dyn;
  ob::SpaceInformationPtr si;
  ob::ProblemDefinitionPtr pdef;
  std::shared_ptr<GraphPlanner> planner;
};

// The planner on `scene`, set up, the scene advanced to `time` [s] first.
PlannerFixture makeFixture(const std::shared_ptr<const Scene>& scene,
                           const std::string& planner_name, double time = 0.0) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  PlannerFixture s;
  s.dyn = std::make_shared<DynamicScene>(scene);
  if (time > 0.0) s.dyn->advance(time);
  s.si = posh::ompl_bridge::makeSpaceInformation(s.dyn);
  s.pdef = makeProblem(s.si, s.dyn->scene());
  s.planner =
      std::dynamic_pointer_cast<GraphPlanner>(posh::planners::allocatePlanner(planner_name, s.si));
  s.planner->setProblemDefinition(s.pdef);
  s.planner->setup();
  return s;
}

PlannerFixture makeFixture(const std::string& scene, const std::string& planner_name) {
  return makeFixture(loadCommittedScene(scene), planner_name);
}

// Executes one step of the last plan as an online app does: the scene advances by dt, the
// planner commits the step to the planned state at t = dt, and that state becomes the new start.
// Returns that state.
ob::ScopedState<> executeOneStep(PlannerFixture& s) {
  const double dt = s.dyn->scene().horizon.dt;
  const Eigen::VectorXd planned = s.planner->plannedStateAt(dt);
  ob::ScopedState<> next(s.si);
  next[0] = planned[0];
  next[1] = planned[1];
  s.dyn->advance(dt);
  s.planner->commitStep(planned.head(2));
  s.pdef->clearStartStates();
  s.pdef->addStartState(next);
  s.pdef->clearSolutionPaths();
  return next;
}

std::shared_ptr<og::PathGeometric> solution(const ob::ProblemDefinitionPtr& pdef) {
  return std::dynamic_pointer_cast<og::PathGeometric>(pdef->getSolutionPath());
}

// A 20 x 20 square with a disc of radius 2 at (10, 10): the analytic truth for custom checkers.
double discClearance(const ob::State* s) {
  const auto* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
  return std::hypot(v[0] - 10.0, v[1] - 10.0) - 2.0;
}

class DiscClearanceChecker : public ob::StateValidityChecker {
 public:
  explicit DiscClearanceChecker(const ob::SpaceInformationPtr& si) : ob::StateValidityChecker(si) {
    specs_.clearanceComputationType = ob::StateValidityCheckerSpecs::EXACT;
  }
  bool isValid(const ob::State* s) const override { return discClearance(s) >= 0.3; }
  double clearance(const ob::State* s) const override { return discClearance(s) - 0.3; }
};

ob::SpaceInformationPtr squareSpace() {
  auto space = std::make_shared<ob::RealVectorStateSpace>(2);
  space->setBounds(0.0, 20.0);
  return std::make_shared<ob::SpaceInformation>(space);
}

ob::ProblemDefinitionPtr squareProblem(const ob::SpaceInformationPtr& si) {
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<> start(si), goal(si);
  start[0] = 2.0;
  start[1] = 9.4;
  goal[0] = 18.0;
  goal[1] = 11.2;
  pdef->setStartAndGoalStates(start, goal);
  return pdef;
}

// Every dense point of the path at least `margin` outside the disc.
void expectClearOfDisc(const og::PathGeometric& path, double margin) {
  for (std::size_t i = 0; i + 1 < path.getStateCount(); ++i) {
    for (int k = 0; k <= 20; ++k) {
      const auto* a = path.getState(i)->as<ob::RealVectorStateSpace::StateType>()->values;
      const auto* b = path.getState(i + 1)->as<ob::RealVectorStateSpace::StateType>()->values;
      const double f = k / 20.0;
      const double x = a[0] + f * (b[0] - a[0]), y = a[1] + f * (b[1] - a[1]);
      ASSERT_GE(std::hypot(x - 10, y - 10) - 2.0, margin) << "at " << x << ", " << y;
    }
  }
}

}  // namespace

TEST(POSH, SolvesTheNarrowPassageAtTimeZeroWithTheDefaultChains) {
  PlannerFixture s = makeFixture("narrow_passage", "POSH");
  EXPECT_EQ(s.planner->getName(), "POSH");
  const int chains = s.planner->settings().graph.chains;
  EXPECT_EQ(chains, posh::graph::TrajectoryGraphSettings{}.chains);
  // Exact means valid against the obstacles now, so plan against them as they are now.
  ASSERT_EQ(s.planner->setParameter("prediction", "none"), "");
  ASSERT_EQ(s.planner->solve(5.0), ob::PlannerStatus::EXACT_SOLUTION);
  EXPECT_GE(minClearance(*solution(s.pdef), *s.dyn), 0.0);
  const auto& g = *s.planner->trajectoryGraph();
  // N_I chains alive; a search rescue (search_regrowth) replaces one of them by its own.
  EXPECT_EQ(g.topology().chains(), chains + (s.planner->classStats().rescued ? 1 : 0));
  int alive_chains = 0;
  std::vector<int> chain_nodes;
  for (int c = 0; c < g.topology().chains(); ++c) {
    g.topology().aliveChainNodes(c, chain_nodes);
    alive_chains += chain_nodes.empty() ? 0 : 1;
  }
  EXPECT_EQ(alive_chains, chains);
  // Arrival at the earliest the search finds (21 m at 0.9 of the 3 m/s limit, about 8 s, times
  // the slack): fewer layers than the 15 s horizon's 30.
  const int layers = g.settings().support_states;
  EXPECT_LT(layers, 30);
  EXPECT_GE(layers, 10);
  EXPECT_EQ(g.topology().aliveNodeCount(), 2u + static_cast<std::size_t>(chains) * (layers - 1));
  // The paper's fixed arrival: the scene's horizon, 30 layers.
  ASSERT_EQ(s.planner->setParameter("arrival", "fixed"), "");
  s.planner->clear();
  ASSERT_EQ(s.planner->solve(5.0), ob::PlannerStatus::EXACT_SOLUTION);
  EXPECT_EQ(s.planner->trajectoryGraph()->topology().aliveNodeCount(),
            2u + static_cast<std::size_t>(chains) * 29u);
}

TEST(POSH, PlannerDataExportsTheWholeGraph) {
  PlannerFixture s = makeFixture("multi_obstacle", "POSH");
  ASSERT_TRUE(s.planner->solve(5.0));
  ob::PlannerData data(s.si);
  s.planner->getPlannerData(data);
  const auto& g = *s.planner->trajectoryGraph();
  EXPECT_EQ(data.numVertices(), g.topology().aliveNodeCount());
  EXPECT_EQ(data.numEdges(), g.topology().aliveEdgeCount());
  EXPECT_EQ(data.numStartVertices(), 1u);
  EXPECT_EQ(data.numGoalVertices(), 1u);
  std::set<int> tags;
  for (unsigned v = 0; v < data.numVertices(); ++v) tags.insert(data.getVertex(v).getTag());
  std::set<int> expected;  // start 0, chains 1..N_I, goal N_I + 1
  for (int t = 0; t <= g.topology().chains() + 1; ++t) expected.insert(t);
  EXPECT_EQ(tags, expected);
  EXPECT_EQ(data.properties.count("iterations INTEGER"), 1u);
  EXPECT_EQ(data.properties.count("cost REAL"), 1u);
  EXPECT_EQ(data.properties["feasible BOOLEAN"], "1");
  ob::Cost weight;
  std::vector<unsigned> out;
  data.getEdges(data.getStartIndex(0), out);
  ASSERT_FALSE(out.empty());
  EXPECT_TRUE(data.getEdgeWeight(data.getStartIndex(0), out[0], &weight));
  EXPECT_TRUE(std::isfinite(weight.value()));
}

TEST(POSH, SolveClearSolveGivesTheSameAnswer) {
  PlannerFixture s = makeFixture("multi_obstacle", "POSH");
  ASSERT_EQ(s.planner->solve(5.0), ob::PlannerStatus::EXACT_SOLUTION);
  const double first = s.planner->trajectoryGraph()->best().cost;
  for (int i = 0; i < 3; ++i) {
    s.planner->clear();
    s.pdef->clearSolutionPaths();
    ASSERT_EQ(s.planner->solve(5.0), ob::PlannerStatus::EXACT_SOLUTION);
    EXPECT_DOUBLE_EQ(s.planner->trajectoryGraph()->best().cost, first);
  }
}

TEST(POSH, AnAlwaysTerminatedConditionStopsBeforeTheFirstIteration) {
  for (const std::string name : {"POSH", "GPMP2", "GPMPGraph"}) {
    PlannerFixture s = makeFixture("narrow_passage", name);
    const ob::PlannerStatus status = s.planner->solve(ob::plannerAlwaysTerminatingCondition());
    // Checked before the graph is even built: no graph, no iteration, no answer.
    EXPECT_EQ(s.planner->lastSummary().iterations, 0) << name;
    EXPECT_EQ(s.planner->trajectoryGraph(), nullptr) << name;
    EXPECT_EQ(status, ob::PlannerStatus::TIMEOUT) << name << ": " << status.asString();
    EXPECT_FALSE(s.pdef->hasSolution()) << name;
    // A tiny budget returns too: either a timeout without a path or an answer with one.
    s.planner->clear();
    s.pdef->clearSolutionPaths();
    const ob::PlannerStatus tiny = s.planner->solve(0.001);
    EXPECT_TRUE(tiny == ob::PlannerStatus::TIMEOUT || tiny == ob::PlannerStatus::EXACT_SOLUTION ||
                tiny == ob::PlannerStatus::APPROXIMATE_SOLUTION)
        << name << ": " << tiny.asString();
    EXPECT_EQ(s.pdef->hasSolution(), tiny != ob::PlannerStatus::TIMEOUT) << name;
  }
}

TEST(POSH, ReturnsWhenOnlyStartAndGoalAreValid) {
  // OMPL's planner test: a checker valid only at the start and the goal. No exact solution, and
  // the call must come back.
  auto si = squareSpace();
  si->setStateValidityChecker([](const ob::State* s) {
    const auto* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
    return (std::hypot(v[0] - 2.0, v[1] - 9.4) < 1e-9) ||
           (std::hypot(v[0] - 18.0, v[1] - 11.2) < 1e-9);
  });
  si->setup();
  auto pdef = squareProblem(si);
  for (const std::string name : {"POSH", "GPMP2"}) {
    auto planner = posh::planners::allocatePlanner(name, si);
    posh::planners::applyParameters(*planner, {{"sdf_resolution", "0.25"}});
    planner->setProblemDefinition(pdef);
    const ob::PlannerStatus status = planner->solve(1.0);
    EXPECT_NE(status, ob::PlannerStatus::EXACT_SOLUTION) << name;
  }
}

// Collects OMPL's error messages while alive (and restores the previous handler and level).
class ErrorCapture : public ompl::msg::OutputHandler {
 public:
  ErrorCapture() : previous_(ompl::msg::getOutputHandler()), level_(ompl::msg::getLogLevel()) {
    ompl::msg::useOutputHandler(this);
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
  }
  ~ErrorCapture() override {
    ompl::msg::useOutputHandler(previous_);
    ompl::msg::setLogLevel(level_);
  }
  void log(const std::string& text, ompl::msg::LogLevel level, const char*, int) override {
    if (level == ompl::msg::LOG_ERROR) errors += text + "\n";
  }
  std::string errors;

 private:
  ompl::msg::OutputHandler* previous_;
  ompl::msg::LogLevel level_;
};

TEST(POSH, RejectsAnSdfResolutionTooFineForTheBounds) {
  // 1 mm cells on a 20 m square would be 4e8 isValid calls and gigabytes of field: setup()
  // refuses with an error that names the parameter, and solve() comes back at once.
  auto si = squareSpace();
  si->setStateValidityChecker([](const ob::State* s) { return discClearance(s) >= 0.3; });
  si->setup();
  for (const std::string name : {"POSH", "GPMP2"}) {
    auto planner = posh::planners::allocatePlanner(name, si);
    posh::planners::applyParameters(*planner, {{"sdf_resolution", "0.001"}});
    planner->setProblemDefinition(squareProblem(si));
    ErrorCapture capture;
    planner->setup();
    EXPECT_FALSE(planner->isSetup()) << name;
    const auto t0 = std::chrono::steady_clock::now();
    const ob::PlannerStatus status = planner->solve(5.0);
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
              posh::test::wallClockBound(1.0));
    EXPECT_NE(status, ob::PlannerStatus::EXACT_SOLUTION) << name;
    EXPECT_NE(status, ob::PlannerStatus::APPROXIMATE_SOLUTION) << name;
    EXPECT_NE(capture.errors.find("sdf_resolution = 0.001"), std::string::npos) << capture.errors;
    EXPECT_NE(capture.errors.find("4e+08 cells"), std::string::npos) << capture.errors;
  }
  // At the limit (1000 x 1000 cells of 2 cm) the field is built.
  auto planner = posh::planners::allocatePlanner("GPMP2", si);
  posh::planners::applyParameters(*planner, {{"sdf_resolution", "0.02"}});
  planner->setProblemDefinition(squareProblem(si));
  planner->setup();
  EXPECT_TRUE(planner->isSetup());
}

TEST(POSH, WorksWithAClearanceOnlyChecker) {
  auto si = squareSpace();
  si->setStateValidityChecker(std::make_shared<DiscClearanceChecker>(si));
  si->setup();
  for (const std::string name : {"POSH", "GPMP2"}) {
    auto pdef = squareProblem(si);
    auto planner = posh::planners::allocatePlanner(name, si);
    planner->setProblemDefinition(pdef);
    ASSERT_EQ(planner->solve(5.0), ob::PlannerStatus::EXACT_SOLUTION) << name;
    expectClearOfDisc(*solution(pdef), 0.3 - 1e-3);
  }
}

TEST(POSH, WorksWithAnIsValidOnlyChecker) {
  auto si = squareSpace();
  si->setStateValidityChecker([](const ob::State* s) { return discClearance(s) >= 0.3; });
  si->setup();
  for (const std::string name : {"POSH", "GPMP2"}) {
    auto pdef = squareProblem(si);
    auto planner = posh::planners::allocatePlanner(name, si);
    planner->setProblemDefinition(pdef);
    ASSERT_EQ(planner->solve(5.0), ob::PlannerStatus::EXACT_SOLUTION) << name;
    // The grid has 20/256 m cells: the field is exact to about a cell.
    expectClearOfDisc(*solution(pdef), 0.3 - 0.08);
  }
}

TEST(POSH, ReplansOnlineThroughTheProblemDefinition) {
  PlannerFixture s = makeFixture("narrow_passage", "POSH");
  // Exactness is judged against the obstacles now, so plan against them as they are now; the
  // paper's graph (four chains, no class keeping) so that only pruning changes the layout.
  ASSERT_EQ(s.planner->setParameter("prediction", "none"), "");
  ASSERT_EQ(s.planner->setParameter("chains", "4"), "");
  posh::planners::applyParameters(*s.planner, {{"ellipse_ratio", "0.6"}, {"keep_classes", "0"}});
  ASSERT_EQ(s.planner->solve(5.0), ob::PlannerStatus::EXACT_SOLUTION);
  const auto& graph = *s.planner->trajectoryGraph();
  std::size_t nodes = graph.topology().aliveNodeCount();
  const std::size_t builds = graph.problem().patternBuilds();
  const std::size_t reuses = graph.problem().patternReuses();
  int exact = 0;
  const int steps = 10;
  for (int step = 1; step <= steps; ++step) {
    const ob::ScopedState<> next = executeOneStep(s);
    const ob::PlannerStatus status = s.planner->solve(5.0);
    exact += status == ob::PlannerStatus::EXACT_SOLUTION ? 1 : 0;
    // The graph was pruned and re-rooted, not rebuilt: same object, one layer further.
    ASSERT_EQ(s.planner->trajectoryGraph(), &graph);
    EXPECT_EQ(graph.rootLayer(), step);
    EXPECT_LT(graph.topology().aliveNodeCount(), nodes);
    nodes = graph.topology().aliveNodeCount();
    EXPECT_NEAR(graph.state(graph.topology().root())[0], next[0], 1e-3);
  }
  // One layout update per committed step; pruned variables stay (factor-free) until they are a
  // quarter of the problem, so most steps keep the pattern and the solver's analysis.
  const std::size_t new_builds = graph.problem().patternBuilds() - builds;
  EXPECT_EQ(new_builds + graph.problem().patternReuses() - reuses, static_cast<std::size_t>(steps));
  EXPECT_LT(new_builds, static_cast<std::size_t>(steps) / 2);
  EXPECT_GE(exact, steps - 2);
}

// The first solve stops at lm_relative_tolerance, the warm-started replans at
// lm_replan_relative_tolerance: a loose replan tolerance changes nothing at t = 0 and ends the
// replan at its first step that lowers the cost by less than half.
TEST(POSH, ReplansStopAtTheReplanTolerance) {
  PlannerFixture strict = makeFixture("multi_obstacle", "POSH");
  PlannerFixture loose = makeFixture("multi_obstacle", "POSH");
  ASSERT_TRUE(strict.planner->params().setParam("lm_replan_relative_tolerance", "1e-9"));
  ASSERT_TRUE(loose.planner->params().setParam("lm_replan_relative_tolerance", "0.5"));
  EXPECT_EQ(loose.planner->settings().graph.replan_relative_tolerance, 0.5);
  EXPECT_FALSE(loose.planner->params().setParam("lm_replan_relative_tolerance", "-1"));
  ASSERT_EQ(strict.planner->solve(5.0), ob::PlannerStatus::EXACT_SOLUTION);
  ASSERT_EQ(loose.planner->solve(5.0), ob::PlannerStatus::EXACT_SOLUTION);
  EXPECT_EQ(strict.planner->lastSummary().iterations, loose.planner->lastSummary().iterations);
  EXPECT_EQ(strict.planner->lastSummary().final_cost, loose.planner->lastSummary().final_cost);

  executeOneStep(strict);
  executeOneStep(loose);
  strict.planner->solve(5.0);
  loose.planner->solve(5.0);
  const auto& s = strict.planner->lastSummary();
  const auto& l = loose.planner->lastSummary();
  EXPECT_LE(l.accepted_steps, 1);
  EXPECT_GT(s.accepted_steps, l.accepted_steps);
  EXPECT_LE(s.final_cost, l.final_cost);
}

TEST(GPMPGraph, KeepsOnlyItsBestPathAfterTheFirstSolve) {
  PlannerFixture s = makeFixture("multi_obstacle", "GPMPGraph");
  ASSERT_EQ(s.planner->solve(5.0), ob::PlannerStatus::EXACT_SOLUTION);
  const auto& g = *s.planner->trajectoryGraph();
  EXPECT_EQ(g.topology().aliveNodeCount(), g.best().nodes.size());
  EXPECT_EQ(g.topology().aliveEdgeCount(), g.best().edges.size());
}

TEST(PlannerRegistry, AllocatesEveryPlannerByName) {
  auto dyn = std::make_shared<DynamicScene>(loadCommittedScene("multi_obstacle"));
  auto si = posh::ompl_bridge::makeSpaceInformation(dyn);
  const auto names = posh::planners::plannerNames();
  for (const std::string expected : {"POSH", "GPMP2", "GPMPGraph", "RRTXstatic", "RRTstar",
                                     "RRTConnect", "BITstar", "InformedRRTstar", "PRMstar"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), expected), names.end()) << expected;
  }
  for (const auto& name : names) {
    auto p = posh::planners::allocatePlanner(name, si);
    ASSERT_TRUE(p) << name;
    EXPECT_EQ(p->getName(), name);
    EXPECT_TRUE(posh::planners::plannerAllocator(name)(si));
  }
  try {
    posh::planners::allocatePlanner("RRTsharp", si);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("POSH"), std::string::npos);  // lists the valid names
  }
  auto posh = posh::planners::allocatePlanner("POSH", si);
  posh::planners::applyParameters(*posh, {{"chains", "6"}, {"interconnect_ratio", "1"}});
  EXPECT_EQ(std::dynamic_pointer_cast<GraphPlanner>(posh)->settings().graph.chains, 6);
}

namespace {

// One disc moving +x at 1 m/s from (3, 5); at t = 3 s it reaches (6, 5) and turns to +y.
std::shared_ptr<const Scene> turningObstacleScene() {
  Scene s = posh::testing::emptySquareScene("turn", Vec3(1, 1, 0), Vec3(19, 19, 0), 10.0);
  posh::scene::Obstacle o;
  o.name = "turner";
  o.shape.kind = posh::scene::ShapeKind::Circle;
  o.shape.radius = 0.5;
  o.center = Vec3(3, 5, 0);
  o.motion.kind = posh::scene::MotionKind::Waypoints;
  o.motion.points = {Vec3(6, 5, 0), Vec3(6, 15, 0)};
  o.motion.speed = 1.0;
  s.obstacles.push_back(o);
  posh::scene::validateScene(s);
  return std::make_shared<const Scene>(s);
}

}  // namespace

// prediction = none reads the obstacle where it is now; constant_velocity extrapolates it from
// its pose and velocity now, so a turn after now is not seen (predicted straight on); oracle
// reads the true, turned pose. Checked at the time a factor 5 s after the root queries.
TEST(Prediction, NoneConstantVelocityAndOracleSeeWhatTheyShould) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  for (const std::string mode : {"none", "constant_velocity", "oracle"}) {
    auto dyn = std::make_shared<DynamicScene>(turningObstacleScene());
    dyn->advance(1.0);  // the disc is at (4, 5), moving +x; it turns at t = 3
    auto si = posh::ompl_bridge::makeSpaceInformation(dyn);
    auto pdef = makeProblem(si, dyn->scene());
    auto planner =
        std::dynamic_pointer_cast<GraphPlanner>(posh::planners::allocatePlanner("POSH", si));
    posh::planners::applyParameters(*planner, {{"prediction", mode}});
    EXPECT_EQ(planner->getParameter("prediction"), mode);
    planner->setProblemDefinition(pdef);
    planner->setup();
    ASSERT_NE(planner->solve(1.0), ob::PlannerStatus::CRASH);
    const auto* graph = planner->trajectoryGraph();
    ASSERT_NE(graph, nullptr);
    EXPECT_EQ(graph->settings().time_aware, mode != "none") << mode;
    const double t = graph->settings().time_aware ? graph->time() + 5.0 : graph->time();
    const Vec3 expected = mode == "none"                ? Vec3(4, 5, 0)   // now
                          : mode == "constant_velocity" ? Vec3(9, 5, 0)   // straight on
                                                        : Vec3(6, 8, 0);  // the truth at t = 6
    EXPECT_NEAR(planner->distanceSource()->minDistance(expected, t), -0.5, 1e-9) << mode;
  }
}

TEST(Prediction, TheFormerTimeAwareParameterIsRejectedWithAPointer) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  auto dyn = std::make_shared<DynamicScene>(turningObstacleScene());
  auto si = posh::ompl_bridge::makeSpaceInformation(dyn);
  auto planner = posh::planners::allocatePlanner("GPMP2", si);
  try {
    posh::planners::applyParameters(*planner, {{"time_aware", "1"}});
    FAIL() << "time_aware was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("prediction=constant_velocity"), std::string::npos)
        << e.what();
  }
  try {
    posh::planners::applyParameters(*planner, {{"prediction", "psychic"}});
    FAIL() << "a bad prediction was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("none | constant_velocity | oracle"), std::string::npos)
        << e.what();
  }
}

namespace {

// A 20 x 20 square, horizon 20 s at dt 0.5, a robot of radius 0.3 at 1.5 m/s, and one disc of
// `radius` on a track along y = 10, sampled every 0.5 s for t in [0, until] at x = x_at(t) (as
// a tracker would: a track is predicted from the samples shown).
std::shared_ptr<const Scene> discTrackScene(const std::string& name, const Vec3& start,
                                            const Vec3& goal, double radius, double until,
                                            const std::function<double(double)>& x_at) {
  Scene s = posh::testing::emptySquareScene(name, start, goal, 20.0);
  s.robot.radius = 0.3;
  s.robot.max_speed = 1.5;
  posh::scene::Obstacle o;
  o.name = "disc";
  o.shape.kind = posh::scene::ShapeKind::Circle;
  o.shape.radius = radius;
  o.center = Vec3(x_at(0.0), 10, 0);
  o.motion.kind = posh::scene::MotionKind::Track;
  for (int k = 0; 0.5 * k <= until + 1e-9; ++k) {
    o.motion.times.push_back(0.5 * k);
    o.motion.points.push_back(Vec3(x_at(0.5 * k), 10, 0));
  }
  s.obstacles.push_back(o);
  posh::scene::validateScene(s);
  return std::make_shared<const Scene>(s);
}

// Start (2, 10), goal (10, 10). A disc of radius 3 creeps -x at 0.1 m/s: at t = 12 s its edge
// is 0.05 m beyond the robot's reach of the goal, and from half a second later it covers the
// goal for the rest of the horizon.
std::shared_ptr<const Scene> goalCoveredLateScene() {
  return discTrackScene("covered_goal", Vec3(2, 10, 0), Vec3(10, 10, 0), 3.0, 40.0,
                        [](double t) { return 14.55 - 0.1 * t; });
}

}  // namespace

// The time model's search finds no way to a goal the prediction covers; a graph built at
// t = 12 s must still arrive by the scene's horizon (the episode's deadline, 8 s = 16 layers
// later), not a whole horizon later: before, it kept the horizon's 40 layers and a robot
// pushed off its goal late crept back too slowly to make it (docs/design.md §4.1).
TEST(TimeModel, AGraphWithNoWayArrivesByTheDeadline) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  for (const std::string name : {"POSH", "GPMP2"}) {
    PlannerFixture s = makeFixture(goalCoveredLateScene(), name, 12.0);
    const auto& planner = s.planner;
    planner->setOnline(true);
    ASSERT_NE(planner->solve(1.0), ob::PlannerStatus::CRASH) << name;
    const auto* graph = planner->trajectoryGraph();
    ASSERT_NE(graph, nullptr) << name;
    // The search's own answer: covered from t = 12.5 s on, so the robot, 8 m away, cannot be
    // at the goal at any layer.
    EXPECT_FALSE(planner->lastPathFeasible()) << name;
    const int left = static_cast<int>(std::lround((20.0 - 12.0) / 0.5));
    EXPECT_LE(graph->settings().support_states, left) << name;
    EXPECT_GE(graph->settings().support_states, posh::graph::kMinArrivalLayers) << name;
    ASSERT_FALSE(planner->lastPathTimes().empty()) << name;
    EXPECT_LE(planner->lastPathTimes().back(), 8.0 + 1e-9) << name;
  }
}

namespace {

// The robot holds its goal (10, 10) of a 20 s horizon; a disc of radius 0.5 runs +x along
// y = 10 at 2 m/s and crosses the goal at t = 21 s, after the horizon (at t = 20 s it is 2 m
// short of the goal, 1.2 m clear of the robot there).
std::shared_ptr<const Scene> crossedAfterTheDeadlineScene() {
  return discTrackScene("crossed_late", Vec3(10, 10, 0), Vec3(10, 10, 0), 0.5, 30.0,
                        [](double t) { return -32.0 + 2.0 * t; });
}

}  // namespace

// A robot at its goal one second before the deadline plans to the deadline only: what the
// prediction says of the time after it cannot make it leave the goal it must be at then.
// With the graph's usual kMinArrivalLayers (2 s) the disc's crossing at 21 s bent the hold away
// from the goal, and the robot ended the episode off it (docs/design.md §4.1).
TEST(TimeModel, AHoldNearTheDeadlineIsNotBentByWhatComesAfterIt) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  for (const std::string name : {"POSH", "GPMP2"}) {
    PlannerFixture s = makeFixture(crossedAfterTheDeadlineScene(), name, 19.0);
    const auto& planner = s.planner;
    planner->setOnline(true);
    ASSERT_NE(planner->solve(1.0), ob::PlannerStatus::CRASH) << name;
    const auto* graph = planner->trajectoryGraph();
    ASSERT_NE(graph, nullptr) << name;
    EXPECT_LE(graph->settings().support_states, posh::graph::kMinDeadlineLayers) << name;
    for (double t = 0.0; t <= 1.0 + 1e-9; t += 0.25) {
      const Eigen::VectorXd x = planner->plannedStateAt(t);
      EXPECT_LT((x.head(2) - Eigen::Vector2d(10, 10)).norm(), 0.05) << name << " at " << t;
    }
  }
}

namespace {

// goalCoveredLateScene's disc, but it turns at t = 12 s and leaves +x at 3 m/s; the robot
// starts 3 m from the goal.
std::shared_ptr<const Scene> goalUncoveredScene() {
  return discTrackScene("uncovered_goal", Vec3(7, 10, 0), Vec3(10, 10, 0), 3.0, 40.0, [](double t) {
    return t <= 12.0 ? 14.55 - 0.1 * t : 13.35 + 3.0 * (t - 12.0);
  });
}

}  // namespace

// At t = 12 s the disc is still seen creeping over the goal: no way, the graph arrives at the
// deadline (8 s later). Half a second on it is seen leaving; the next solve searches again
// instead of keeping the deadline's arrival, and plans to arrive about when the robot can.
TEST(TimeModel, AGraphWithNoWaySearchesAgainAtTheNextStep) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  for (const std::string name : {"POSH", "GPMP2"}) {
    PlannerFixture s = makeFixture(goalUncoveredScene(), name, 12.0);
    s.planner->setOnline(true);
    ASSERT_NE(s.planner->solve(1.0), ob::PlannerStatus::CRASH) << name;
    ASSERT_FALSE(s.planner->lastPathTimes().empty()) << name;
    EXPECT_NEAR(s.planner->lastPathTimes().back(), 8.0, 1e-9) << name;
    executeOneStep(s);
    ASSERT_NE(s.planner->solve(1.0), ob::PlannerStatus::CRASH) << name;
    // 3 m at 0.9 of 1.5 m/s with the arrival slack 1.1: about 2.5 s; kept, it would be 7.5 s.
    ASSERT_FALSE(s.planner->lastPathTimes().empty()) << name;
    EXPECT_LT(s.planner->lastPathTimes().back(), 4.0) << name;
    EXPECT_TRUE(s.planner->lastPathFeasible()) << name;
  }
}
