// An OMPL application with its own moving obstacle (no POSH scene), planned online with POSH.
//
//   demo_app_moving_world
//
// The world: a 20 x 12 m room split by a wall at x = 10 with an upper and a lower gap. A door
// (a disc of radius 1.2 m) waits above the upper gap and, at t = 2 s, starts sliding down to
// close it. The robot (radius 0.4 m) goes from (2, 9) to (18, 9): through the upper gap is
// the short way.
//
// The application knows where its door is and how fast it moves *now*, never its schedule: its
// validity checker (a posh::ompl_bridge::TimedValidityChecker) answers for a state at time t
// by extrapolating the door at its current velocity. POSH reads it at its factors' own times,
// keeps chains through both gaps, and when the door starts moving switches from the upper to the
// lower gap. Every step prints the gap the plan uses; the run ends with the executed motion
// checked against the door's true motion.
// Exit code: 0 when the robot reached the goal without collision after switching gap, else 1.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/util/Console.h>

#include "posh/ompl_bridge/TimedValidity.h"
#include "posh/planners/GraphPlanner.h"
#include "posh/planners/PlannerRegistry.h"
#include "posh/util/Limits.h"

namespace ob = ompl::base;

namespace {

constexpr double kRobotRadius = 0.4;          // [m]
constexpr double kDoorRadius = 1.2;           // [m]
constexpr double kWallX = 10.0;               // wall centre line [m], 1 m thick
constexpr double kUpperGap[2] = {7.5, 10.5};  // y extent of the upper gap [m]
constexpr double kLowerGap[2] = {1.5, 4.5};   // and of the lower one

// The door's true motion: parked at y = 13.5 until t = 2 s, then down at 1.2 m/s to y = 9
// (in the upper gap), where it stays.
double doorY(double t) {
  return std::max(9.0, 13.5 - 1.2 * std::max(0.0, t - 2.0));
}
double doorVelocity(double t) {
  return t > 2.0 && doorY(t) > 9.0 ? -1.2 : 0.0;
}

// Distance from (x, y) to an axis-aligned box [x0, x1] x [y0, y1] (negative inside).
double boxDistance(double x, double y, double x0, double x1, double y0, double y1) {
  const double dx = std::max({x0 - x, 0.0, x - x1});
  const double dy = std::max({y0 - y, 0.0, y - y1});
  if (dx > 0.0 || dy > 0.0) return std::hypot(dx, dy);
  return -std::min({x - x0, x1 - x, y - y0, y1 - y});
}

// Clearance of the robot centre (x, y) with the door centred at door_y [m].
double clearanceAround(double x, double y, double door_y) {
  double c = std::hypot(x - kWallX, y - door_y) - kDoorRadius;
  const double x0 = kWallX - 0.5, x1 = kWallX + 0.5;
  c = std::min(c, boxDistance(x, y, x0, x1, -1.0, kLowerGap[0]));
  c = std::min(c, boxDistance(x, y, x0, x1, kLowerGap[1], kUpperGap[0]));
  c = std::min(c, boxDistance(x, y, x0, x1, kUpperGap[1], 13.0));
  return c - kRobotRadius;
}

// The application's checker: the door as the application knows it at `now` (its position and
// velocity), extrapolated to the asked time.
class DoorWorld : public posh::ompl_bridge::TimedValidityChecker {
 public:
  explicit DoorWorld(const ob::SpaceInformationPtr& si) : TimedValidityChecker(si) {
    specs_.clearanceComputationType = ob::StateValidityCheckerSpecs::EXACT;
  }
  double now() const override { return now_; }
  bool isValidAt(const ob::State* s, double t) const override {
    return si_->satisfiesBounds(s) && clearanceAt(s, t) > 0.0;
  }
  double clearanceAt(const ob::State* s, double t) const override {
    const auto* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
    const double predicted = std::max(9.0, door_y_ + door_v_ * (t - now_));
    return clearanceAround(v[0], v[1], predicted);
  }
  // The application's sensing: the door's pose and velocity at time t.
  void observe(double t) {
    now_ = t;
    door_y_ = doorY(t);
    door_v_ = doorVelocity(t);
  }

 private:
  double now_ = 0.0, door_y_ = doorY(0.0), door_v_ = 0.0;
};

// Which gap the plan crosses the wall through: "upper", "lower" or "-" (no crossing left).
const char* gapOf(const posh::planners::GraphPlanner& planner) {
  for (const auto& x : planner.lastPathStates()) {
    if (std::abs(x[0] - kWallX) < 0.5)
      return x[1] > 0.5 * (kLowerGap[1] + kUpperGap[0]) ? "upper" : "lower";
  }
  return "-";
}

}  // namespace

int main() {
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  auto space = std::make_shared<ob::RealVectorStateSpace>(2);
  ob::RealVectorBounds bounds(2);
  bounds.setLow(0, 0.0);
  bounds.setLow(1, 0.0);
  bounds.setHigh(0, 20.0);
  bounds.setHigh(1, 12.0);
  space->setBounds(bounds);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  auto world = std::make_shared<DoorWorld>(si);
  si->setStateValidityChecker(world);
  si->setup();

  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<> start(si), goal(si);
  start[0] = 2.0;
  start[1] = 9.0;
  goal[0] = 18.0;
  goal[1] = 9.0;
  pdef->setStartAndGoalStates(start, goal, posh::util::kGoalThreshold);

  // 20 s to the goal in 0.5 s steps; six chains, so both gaps have chains; the app's checker
  // is read at the factors' own times (prediction other than none).
  const double dt = 0.5;
  auto planner = std::dynamic_pointer_cast<posh::planners::GraphPlanner>(
      posh::planners::allocatePlanner("POSH", si));
  posh::planners::applyParameters(*planner, {{"prediction", "constant_velocity"},
                                             {"total_time", "20"},
                                             {"support_states", "40"},
                                             {"safety_distance", "0.3"},
                                             {"ellipse_ratio", "0.8"}});
  planner->setProblemDefinition(pdef);
  planner->setup();

  std::printf("%6s  %16s  %-7s  %-22s  %8s\n", "t [s]", "position [m]", "gap", "status", "ms");
  Eigen::Vector2d position(2.0, 9.0);
  std::string previous_gap;
  int switches = 0;
  double worst = 1e300;  // executed clearance against the door's true motion [m]
  const int steps = 40;
  for (int step = 0; step < steps; ++step) {
    const double t = step * dt;
    world->observe(t);
    if (step > 0) {
      planner->commitStep(position);
      ob::ScopedState<> measured(si);
      measured[0] = position.x();
      measured[1] = position.y();
      pdef->clearStartStates();
      pdef->addStartState(measured);
      pdef->clearSolutionPaths();
    }
    const auto t0 = std::chrono::steady_clock::now();
    const ob::PlannerStatus status = planner->solve(1.0);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (planner->lastPathStates().empty()) {
      std::printf("%6.2f  no plan (%s)\n", t, status.asString().c_str());
      return 1;
    }
    const std::string gap = gapOf(*planner);
    if (!previous_gap.empty() && gap != "-" && previous_gap != "-" && gap != previous_gap) {
      ++switches;
    }
    if (gap != "-") previous_gap = gap;
    std::printf("%6.2f  (%6.2f, %6.2f)  %-7s  %-22s  %8.2f\n", t, position.x(), position.y(),
                gap.c_str(), status.asString().c_str(), ms);
    // Execute one period of the plan, checked densely against the door's true motion.
    const auto& states = planner->lastPathStates();
    const auto& times = planner->lastPathTimes();
    for (std::size_t k = 0; k < states.size() && times[k] <= dt + 1e-9; ++k) {
      worst = std::min(worst, clearanceAround(states[k][0], states[k][1], doorY(t + times[k])));
    }
    const Eigen::VectorXd next = planner->plannedStateAt(dt);
    position = next.head(2);
    if ((position - Eigen::Vector2d(18.0, 9.0)).norm() <= 0.05) break;
  }
  const double to_goal = (position - Eigen::Vector2d(18.0, 9.0)).norm();
  const bool reached = to_goal <= kRobotRadius;
  const bool collided = worst < 0.0;
  std::printf("gap switches: %d; smallest executed clearance %.3f m; distance to goal %.3f m; %s\n",
              switches, worst, to_goal,
              reached && !collided && switches > 0 ? "success" : "failure");
  return reached && !collided && switches > 0 ? 0 : 1;
}
