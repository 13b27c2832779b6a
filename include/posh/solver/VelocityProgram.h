#pragma once
/// @file
/// The velocity choice of optimal reciprocal collision avoidance (ORCA; van den Berg, Guy, Lin
/// and Manocha, "Reciprocal n-body collision avoidance", 2011): each neighbour rules out a
/// half-plane of velocities, and the robot takes the velocity nearest its preferred one within
/// its speed disc and every half-plane, or, when none satisfies them all, the one whose worst
/// violation is least. Plain plane geometry (docs/design.md §15): knows nothing of scenes,
/// obstacles' shapes or OMPL.

#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace posh::solver {

/// The velocities v with (v - point) . normal >= 0; `normal` has unit length. [m/s]
struct HalfPlane {
  Eigen::Vector2d point = Eigen::Vector2d::Zero();
  Eigen::Vector2d normal = Eigen::Vector2d::UnitX();
};

struct VelocityChoice {
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();  ///< [m/s], |velocity| <= max_speed
  /// Every half-plane holds (to 1e-9 m/s). Otherwise `velocity` keeps the hard half-planes
  /// (when they alone admit a velocity) and violates the others by at most `violation`, the
  /// least such bound, and is the velocity nearest the preferred one among those that do.
  bool feasible = false;
  /// Largest (point - velocity) . normal over the relaxed half-planes; 0 when feasible [m/s].
  double violation = 0.0;
};

/// The velocity nearest `preferred` with |v| <= max_speed (>= 0) and v in every half-plane. The
/// first `hard` planes are relaxed only when they alone admit no velocity in the disc (ORCA keeps
/// the static obstacles' constraints while it trades off the moving ones'). Cost
/// O(planes^2) per feasibility test, about 50 tests when infeasible.
VelocityChoice nearestVelocity(const std::vector<HalfPlane>& planes, std::size_t hard,
                               const Eigen::Vector2d& preferred, double max_speed);

/// The half-plane of velocities that ORCA leaves the robot against one disc neighbour.
/// - relative_position: neighbour centre minus robot centre [m]
/// - own_velocity: the robot's current velocity (ORCA's optimisation velocity) [m/s]
/// - neighbour_velocity [m/s]; combined_radius: robot radius + neighbour radius (+ a margin) [m]
/// - horizon: a velocity in the half-plane keeps the discs apart for this long at constant
///   velocities (with responsibility 1) [s] (> 0)
/// - step: the control period; discs that overlap already are separated within it [s] (> 0)
/// - responsibility: the share of the avoidance the robot takes (1: a neighbour that does not
///   react, such as a recorded person; 0.5: ORCA's reciprocal agents)
/// With responsibility 1, every velocity of the half-plane is outside the velocity obstacle
/// {v : |relative_position - (v - neighbour_velocity) t| < combined_radius for some t in [0,
/// horizon]} when the discs do not overlap now, and its boundary line touches it.
HalfPlane orcaHalfPlane(const Eigen::Vector2d& relative_position,
                        const Eigen::Vector2d& own_velocity,
                        const Eigen::Vector2d& neighbour_velocity, double combined_radius,
                        double horizon, double step, double responsibility);

}  // namespace posh::solver
