#pragma once
/// @file
/// Levenberg-Marquardt over a sparse Problem (docs/design.md §3).

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "posh/solver/LinearSolver.h"
#include "posh/solver/Problem.h"

namespace posh::solver {

/// How lambda scales the damping term added to J^T J.
enum class DampingMode {
  /// lambda * diag(J^T J), each entry clamped to [min_diagonal, max_diagonal] (Marquardt):
  /// invariant to the scaling of each unknown, which matters when 1e-4 priors (weight 1e8) and
  /// GP priors (weight ~1e2) share a system.
  Marquardt,
  /// lambda * I (Levenberg).
  Identity,
};

/// How lambda changes after a step.
enum class LambdaPolicy {
  /// Accepted step: lambda *= lambda_down (floored at lambda_min); rejected: lambda *= lambda_up.
  Fixed,
  /// Nielsen (1999): accepted: lambda *= max(1/3, 1 - (2 rho - 1)^3), nu = 2; rejected:
  /// lambda *= nu, nu *= 2. Adapts to the gain ratio rho instead of a fixed factor.
  Nielsen,
  /// Fixed, except that an accepted step lowers lambda only as far as its gain ratio rho
  /// (actual / predicted decrease) vouches for the model: rho >= 0.75: lambda *= lambda_down;
  /// 0.25 <= rho < 0.75: lambda *= sqrt(lambda_down); rho < 0.25: lambda unchanged. Rejected:
  /// lambda *= lambda_up. With the obstacle hinges, Fixed accepted a step at some lambda with
  /// rho ~ 0.2, dropped lambda tenfold and had the next step rejected, every other iteration
  /// (docs/performance.md, "Replan damping").
  GainRatio,
  /// Fixed, except that an accepted step does not lower lambda to or below a lambda that was
  /// rejected since the last good step (gain ratio rho >= 0.75): lambda stays at the smallest
  /// value that worked after that rejection, lambda_rejected * lambda_up, until a step's rho
  /// says the model is good again. With the obstacle hinges, Fixed spent the slow tail of a
  /// solve alternating an accepted step at lambda (rho ~ 0.3) with a rejected one at
  /// lambda / 10 (docs/performance.md, "Rejected-damping floor"). Unlike GainRatio it leaves
  /// every step before the first rejection as Fixed takes it.
  RejectedFloor,
};

/// Why optimize() stopped.
enum class TerminationReason {
  ConvergedRelative,  ///< an accepted step decreased the cost by less than relative_tolerance
  ConvergedAbsolute,  ///< cost <= absolute_tolerance
  ConvergedGradient,  ///< max |J^T e| <= gradient_tolerance
  ConvergedStep,      ///< step norm <= step_tolerance * (|x| + step_tolerance)
  MaxIterations,      ///< max_iterations step attempts made
  Terminated,         ///< should_stop returned true
  LambdaOverflow,     ///< lambda exceeded lambda_max without finding a decreasing step
  InvalidInitial,     ///< the initial cost is not finite; values left unchanged
  NoVariables,        ///< the problem has nothing to optimise
};

/// Stable lowercase name (user-visible in reports), e.g. "converged_relative" for
/// ConvergedRelative.
std::string toString(TerminationReason reason);

/// Options with the defaults used by the planners. Plain struct, copyable.
struct LevenbergMarquardtOptions {
  double lambda_initial = 1e-5;  ///< initial damping (as in the POSH paper)
  DampingMode damping = DampingMode::Marquardt;
  /// Fixed: GainRatio took 15-30 % fewer iterations on the forests but lowered the families'
  /// success rates by 3-4 points (docs/performance.md, "Replan damping"); RejectedFloor took
  /// 14-27 % fewer replan iterations, with successes within noise but not "same or better"
  /// (docs/performance.md, "Rejected-damping floor").
  LambdaPolicy lambda_policy = LambdaPolicy::Fixed;
  /// Factor on a rejected step / failed factorisation (Fixed, GainRatio, RejectedFloor).
  double lambda_up = 10.0;
  double lambda_down = 0.1;  ///< factor on an accepted step (Fixed; GainRatio: a good one)
  /// Lambda never goes below this. Default = lambda_initial: with hinge costs the Gauss-Newton
  /// model is over-optimistic whenever a step brings new points near an obstacle, and a lambda
  /// decayed to 1e-12 then needed a streak of 7-9 rejected steps to climb back (GPMP2 on
  /// multi_obstacle: 85 iterations with a 1e-12 floor, 58 with this one, same optimum).
  double lambda_min = 1e-5;
  double lambda_max = 1e10;           ///< exceeding it ends with LambdaOverflow
  double min_diagonal = 1e-6;         ///< Marquardt: lower clamp of diag(J^T J) (makes H + D PD)
  double max_diagonal = 1e32;         ///< Marquardt: upper clamp of diag(J^T J)
  int max_iterations = 100;           ///< step attempts (accepted or rejected), >= 0
  double relative_tolerance = 1e-5;   ///< stop when (F_old - F_new) / F_old < this
  double absolute_tolerance = 0.0;    ///< stop when the cost F <= this
  double gradient_tolerance = 1e-10;  ///< stop when max |J^T e| <= this
  double step_tolerance = 1e-12;      ///< stop when |dx| <= tol * (|x| + tol)
  /// Checked before every step attempt; returning true ends with `terminated`, keeping the best
  /// values found so far. Must be cheap; called from the optimising thread.
  std::function<bool()> should_stop;
  /// Back-end name for makeLinearSolver().
  std::string linear_solver = defaultLinearSolverName();
  bool record_history = true;  ///< fill Summary::cost_history
};

/// Checks every numeric field. @throws std::invalid_argument naming the field, its rule and
/// the value (the linear solver name is checked by makeLinearSolver()).
void validate(const LevenbergMarquardtOptions& options);

/// What optimize() did. Times are wall-clock seconds.
struct LevenbergMarquardtSummary {
  int iterations = 0;             ///< step attempts (each one linear solve attempt)
  int accepted_steps = 0;         ///< attempts that decreased the cost
  int failed_factorizations = 0;  ///< attempts whose damped system was not PD
  double initial_cost = 0.0;
  double final_cost = 0.0;
  double initial_lambda = 0.0;  ///< damping of the first step attempt
  double final_lambda = 0.0;
  /// Evaluating the factors with Jacobians and assembling H, g at the initial point (the
  /// linearisation of an accepted step is done with its trial, in time_evaluate).
  double time_linearize = 0.0;
  /// Bringing the normal-equation layout up to date after a structure change (a new pattern,
  /// or the factors' places in a kept one).
  double time_pattern = 0.0;
  double time_analyze = 0.0;    ///< symbolic analysis (only when the pattern changed)
  double time_factorize = 0.0;  ///< numeric factorisation
  double time_solve = 0.0;      ///< triangular solves
  /// Trial points: their cost and linearisation, stopped early once the cost shows rejection.
  double time_evaluate = 0.0;
  double time_total = 0.0;
  bool pattern_rebuilt = false;  ///< the normal-equation pattern was (re)built by this call
  bool analyzed = false;         ///< the symbolic analysis was (re)done by this call
  TerminationReason termination = TerminationReason::MaxIterations;
  /// Cost at the start and after every accepted step (non-increasing by construction).
  std::vector<double> cost_history;

  bool converged() const;
  /// One-line human-readable report.
  std::string report() const;
};

/// Sparse Levenberg-Marquardt. Minimises sum 0.5 ||e_k||^2 of a Problem starting from (warm
/// start) and writing back to the problem's current values. A step is accepted only when the
/// cost decreases and is finite, so values never become NaN and the cost never rises; a damped
/// system that is not positive definite raises lambda and retries.
///
/// Keeps the linear back-end and its symbolic analysis between optimize() calls: re-optimising
/// the same Problem after only values changed redoes numeric work only. Not thread-safe; use one
/// instance per thread (different instances on different Problems are independent).
class LevenbergMarquardt {
 public:
  /// @throws std::invalid_argument for invalid options (validate()) or an unknown
  /// options.linear_solver.
  explicit LevenbergMarquardt(LevenbergMarquardtOptions options = {});

  const LevenbergMarquardtOptions& options() const { return options_; }
  /// Replace the options (re-creates the back-end if its name changed).
  /// @throws std::invalid_argument as the constructor.
  void setOptions(LevenbergMarquardtOptions options);

  /// Optimise `problem` in place.
  LevenbergMarquardtSummary optimize(Problem& problem);

  /// Symbolic analyses done by this optimiser so far (one per new pattern).
  std::size_t analyses() const { return analyses_; }

 private:
  LevenbergMarquardtOptions options_;
  std::unique_ptr<LinearSolver> linear_solver_;
  std::uint64_t analyzed_pattern_ = 0;
  std::size_t analyses_ = 0;
  // Work vectors, resized only when the problem size changes.
  Eigen::VectorXd damping_, step_, rhs_, trial_;
};

}  // namespace posh::solver
