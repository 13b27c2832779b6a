// An OMPL application built against an installed POSH, as a navigation app uses it: SimpleSetup
// with POSH chosen by name, its own moving obstacle (a TimedValidityChecker, no POSH scene), a
// goal changed between solves, then a few online steps. Prints one line per check and exits 0
// only when every check holds:
//   - the plan to the new goal ends there, without a jump (no segment longer than 1.5 m);
//   - at every planned time the robot keeps clear of the obstacle's true pose;
//   - online steps (commitStep + the same start) keep planning against the moving obstacle.

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>

#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/util/Console.h>

#include "posh/ompl_bridge/TimedValidity.h"
#include "posh/planners/GraphPlanner.h"
#include "posh/planners/PlannerRegistry.h"

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

// A disc of radius 1.5 m (the robot's extent included) moving down at 1 m/s through x = 10.
double discClearance(double x, double y, double t) {
  return std::hypot(x - 10.0, y - (9.0 - t)) - 1.5;
}

class MovingDisc : public posh::ompl_bridge::TimedValidityChecker {
 public:
  explicit MovingDisc(const ob::SpaceInformationPtr& si) : TimedValidityChecker(si) {
    specs_.clearanceComputationType = ob::StateValidityCheckerSpecs::EXACT;
  }
  double now() const override { return now_; }
  bool isValidAt(const ob::State* s, double t) const override {
    return si_->satisfiesBounds(s) && clearanceAt(s, t) > 0.0;
  }
  double clearanceAt(const ob::State* s, double t) const override {
    const auto* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
    return discClearance(v[0], v[1], t);
  }
  double now_ = 0.0;
};

ob::ScopedState<> at(const ob::SpaceInformationPtr& si, double x, double y) {
  ob::ScopedState<> s(si);
  s[0] = x;
  s[1] = y;
  return s;
}

bool report(const char* what, bool ok) {
  std::cout << (ok ? "ok   " : "FAIL ") << what << "\n";
  return ok;
}

}  // namespace

int main() {
  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
  auto space = std::make_shared<ob::RealVectorStateSpace>(2);
  ob::RealVectorBounds bounds(2);
  bounds.setLow(0.0);
  bounds.setHigh(0, 20.0);
  bounds.setHigh(1, 10.0);
  space->setBounds(bounds);
  og::SimpleSetup ss(space);
  auto world = std::make_shared<MovingDisc>(ss.getSpaceInformation());
  ss.setStateValidityChecker(world);
  const ob::SpaceInformationPtr& si = ss.getSpaceInformation();
  ss.setPlanner(posh::planners::allocatePlanner("POSH", si));
  posh::planners::applyParameters(*ss.getPlanner(),
                                  {{"total_time", "10"}, {"support_states", "40"}});
  auto& posh_planner = dynamic_cast<posh::planners::GraphPlanner&>(*ss.getPlanner());

  bool all = true;
  ss.setStartAndGoalStates(at(si, 1.0, 5.0), at(si, 19.0, 8.0));
  all &= report("first goal: exact", ss.solve(5.0) == ob::PlannerStatus::EXACT_SOLUTION);

  // A new target is clicked: the next solve plans for it.
  ss.setGoalState(at(si, 19.0, 2.0));
  ss.getProblemDefinition()->clearSolutionPaths();
  all &= report("new goal: exact", ss.solve(5.0) == ob::PlannerStatus::EXACT_SOLUTION);
  og::PathGeometric& path = ss.getSolutionPath();
  const auto* last =
      path.getState(path.getStateCount() - 1)->as<ob::RealVectorStateSpace::StateType>();
  all &= report("new goal: the path ends there",
                std::hypot(last->values[0] - 19.0, last->values[1] - 2.0) < 1e-9);
  double longest = 0.0;
  for (std::size_t i = 0; i + 1 < path.getStateCount(); ++i) {
    longest = std::max(longest, si->distance(path.getState(i), path.getState(i + 1)));
  }
  all &= report("new goal: no segment longer than 1.5 m", longest < 1.5);

  // The plan keeps clear of where the disc is at each planned time.
  auto clearOfTheDisc = [&](double now) {
    double c = 1e300;
    const auto& states = posh_planner.lastPathStates();
    const auto& times = posh_planner.lastPathTimes();
    for (std::size_t i = 0; i < states.size(); ++i) {
      c = std::min(c, discClearance(states[i][0], states[i][1], now + times[i]));
    }
    return c >= -1e-3;
  };
  all &= report("new goal: clear of the moving disc at the planned times", clearOfTheDisc(0.0));

  // Online: the app's clock advances, the planner steps, the problem's start follows.
  bool online_ok = true;
  const double dt = 0.25;
  for (int step = 1; step <= 8; ++step) {
    const Eigen::VectorXd next = posh_planner.plannedStateAt(dt);
    world->now_ += dt;
    posh_planner.commitStep(next.head(2));
    ss.getProblemDefinition()->clearStartStates();
    ss.getProblemDefinition()->addStartState(at(si, next[0], next[1]));
    ss.getProblemDefinition()->clearSolutionPaths();
    ss.solve(1.0);
    online_ok = online_ok && !posh_planner.lastPathStates().empty() && clearOfTheDisc(world->now_);
  }
  all &= report("online steps: clear of the moving disc", online_ok);
  std::cout << (all ? "moving app: all checks passed" : "moving app: a check failed") << "\n";
  return all ? 0 : 1;
}
