#include "posh/solver/LevenbergMarquardt.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

namespace posh::solver {

namespace {
using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
}  // namespace

std::string toString(TerminationReason reason) {
  switch (reason) {
    case TerminationReason::ConvergedRelative:
      return "converged_relative";
    case TerminationReason::ConvergedAbsolute:
      return "converged_absolute";
    case TerminationReason::ConvergedGradient:
      return "converged_gradient";
    case TerminationReason::ConvergedStep:
      return "converged_step";
    case TerminationReason::MaxIterations:
      return "max_iterations";
    case TerminationReason::Terminated:
      return "terminated";
    case TerminationReason::LambdaOverflow:
      return "lambda_overflow";
    case TerminationReason::InvalidInitial:
      return "invalid_initial";
    case TerminationReason::NoVariables:
      return "no_variables";
  }
  return "unknown";
}

bool LevenbergMarquardtSummary::converged() const {
  return termination == TerminationReason::ConvergedRelative ||
         termination == TerminationReason::ConvergedAbsolute ||
         termination == TerminationReason::ConvergedGradient ||
         termination == TerminationReason::ConvergedStep;
}

std::string LevenbergMarquardtSummary::report() const {
  std::ostringstream os;
  os << "LM: " << toString(termination) << ", " << iterations << " iterations (" << accepted_steps
     << " accepted), cost " << initial_cost << " -> " << final_cost << ", " << time_total * 1e3
     << " ms (pattern " << time_pattern * 1e3 << ", linearize " << time_linearize * 1e3
     << ", analyze " << time_analyze * 1e3 << ", factorize " << time_factorize * 1e3 << ", solve "
     << time_solve * 1e3 << ", evaluate " << time_evaluate * 1e3 << ")";
  return os.str();
}

void validate(const LevenbergMarquardtOptions& o) {
  auto require = [](bool ok, const char* field, const char* rule, double value) {
    if (ok) return;
    std::ostringstream s;
    s << "LevenbergMarquardtOptions." << field << " must be " << rule << " (got " << value << ")";
    throw std::invalid_argument(s.str());
  };
  auto finite = [](double v) { return std::isfinite(v); };
  require(o.lambda_initial > 0 && finite(o.lambda_initial), "lambda_initial", "finite and > 0",
          o.lambda_initial);
  require(o.lambda_up > 1 && finite(o.lambda_up), "lambda_up", "finite and > 1", o.lambda_up);
  require(o.lambda_down > 0 && o.lambda_down <= 1, "lambda_down", "in (0, 1]", o.lambda_down);
  require(o.lambda_min >= 0 && finite(o.lambda_min), "lambda_min", "finite and >= 0", o.lambda_min);
  require(o.lambda_max > o.lambda_min, "lambda_max", "> lambda_min", o.lambda_max);
  require(o.min_diagonal >= 0 && finite(o.min_diagonal), "min_diagonal", "finite and >= 0",
          o.min_diagonal);
  require(o.max_diagonal >= o.min_diagonal, "max_diagonal", ">= min_diagonal", o.max_diagonal);
  require(o.max_iterations >= 0, "max_iterations", ">= 0", o.max_iterations);
  require(o.relative_tolerance >= 0 && finite(o.relative_tolerance), "relative_tolerance",
          "finite and >= 0", o.relative_tolerance);
  require(o.absolute_tolerance >= 0 && finite(o.absolute_tolerance), "absolute_tolerance",
          "finite and >= 0", o.absolute_tolerance);
  require(o.gradient_tolerance >= 0 && finite(o.gradient_tolerance), "gradient_tolerance",
          "finite and >= 0", o.gradient_tolerance);
  require(o.step_tolerance >= 0 && finite(o.step_tolerance), "step_tolerance", "finite and >= 0",
          o.step_tolerance);
}

LevenbergMarquardt::LevenbergMarquardt(LevenbergMarquardtOptions options)
    : options_((validate(options), std::move(options))),
      linear_solver_(makeLinearSolver(options_.linear_solver)) {}

void LevenbergMarquardt::setOptions(LevenbergMarquardtOptions options) {
  validate(options);
  if (options.linear_solver != options_.linear_solver) {
    linear_solver_ = makeLinearSolver(options.linear_solver);
    analyzed_pattern_ = 0;
  }
  options_ = std::move(options);
}

LevenbergMarquardtSummary LevenbergMarquardt::optimize(Problem& problem) {
  const auto t_start = Clock::now();
  const LevenbergMarquardtOptions& o = options_;
  LevenbergMarquardtSummary s;

  // The condition is polled before each expensive phase of the first iteration too (pattern,
  // first linearisation, symbolic analysis): on a fresh graph these take milliseconds, more
  // than a short time limit allows.
  auto stopRequested = [&] {
    if (!o.should_stop || !o.should_stop()) return false;
    s.termination = TerminationReason::Terminated;
    s.time_total = secondsSince(t_start);
    return true;
  };
  if (stopRequested()) return s;  // costs not evaluated: left at 0
  const std::size_t builds_before = problem.patternBuilds();
  const std::size_t reuses_before = problem.patternReuses();
  NormalEquations& ne = problem.normalEquations();
  s.pattern_rebuilt = problem.patternBuilds() != builds_before;
  if (s.pattern_rebuilt || problem.patternReuses() != reuses_before)
    s.time_pattern = secondsSince(t_start);
  const int n = ne.dimension();
  if (n == 0) {
    s.initial_cost = s.final_cost = problem.cost();
    s.termination = TerminationReason::NoVariables;
    s.time_total = secondsSince(t_start);
    return s;
  }
  if (stopRequested()) return s;  // costs not evaluated: left at 0
  Eigen::VectorXd& x = problem.valueData();
  if (damping_.size() != n) {
    damping_.resize(n);
    step_.resize(n);
    rhs_.resize(n);
    trial_.resize(n);
  }

  // The linearisations poll should_stop as well (an interrupted trial is rejected, an
  // interrupted first linearisation ends the call as terminated); cleared on every return.
  struct InterruptGuard {
    NormalEquations& ne;
    ~InterruptGuard() { ne.setInterrupt(nullptr); }
  } guard{ne};
  if (o.should_stop) ne.setInterrupt(&o.should_stop);

  auto t0 = Clock::now();
  double cost = ne.linearize(x);
  s.time_linearize += secondsSince(t0);
  if (std::isinf(cost) && stopRequested()) return s;
  s.initial_cost = s.final_cost = cost;
  if (!std::isfinite(cost)) {
    s.termination = TerminationReason::InvalidInitial;
    s.time_total = secondsSince(t_start);
    return s;
  }
  if (o.record_history) {
    // One allocation per call: every accepted step then records without allocating.
    s.cost_history.reserve(static_cast<std::size_t>(o.max_iterations) + 1);
    s.cost_history.push_back(cost);
  }
  if (stopRequested()) return s;

  if (ne.patternId() != analyzed_pattern_) {
    t0 = Clock::now();
    linear_solver_->analyzePattern(ne.matrix(), ne.blockDim());
    s.time_analyze += secondsSince(t0);
    analyzed_pattern_ = ne.patternId();
    ++analyses_;
    s.analyzed = true;
  }

  // Convergence tests that depend only on the current linearisation point.
  auto convergedHere = [&](double c) {
    if (c <= o.absolute_tolerance) {
      s.termination = TerminationReason::ConvergedAbsolute;
      return true;
    }
    if (ne.gradient().lpNorm<Eigen::Infinity>() <= o.gradient_tolerance) {
      s.termination = TerminationReason::ConvergedGradient;
      return true;
    }
    return false;
  };

  double lambda = std::max(o.lambda_initial, o.lambda_min);
  s.initial_lambda = lambda;
  double nu = 2.0;
  // RejectedFloor: an accepted step keeps lambda at or above this (0: no floor).
  double rejected_floor = 0.0;
  // Raise lambda after a rejected step or a failed factorisation; false on overflow.
  auto raiseLambda = [&]() {
    if (o.lambda_policy == LambdaPolicy::Nielsen) {
      lambda *= nu;
      nu *= 2.0;
    } else {
      if (o.lambda_policy == LambdaPolicy::RejectedFloor) rejected_floor = lambda * o.lambda_up;
      lambda *= o.lambda_up;
    }
    if (!(lambda <= o.lambda_max)) {
      s.termination = TerminationReason::LambdaOverflow;
      return false;
    }
    return true;
  };

  bool done = convergedHere(cost);
  while (!done) {
    if (s.iterations >= o.max_iterations) {
      s.termination = TerminationReason::MaxIterations;
      break;
    }
    if (o.should_stop && o.should_stop()) {
      s.termination = TerminationReason::Terminated;
      break;
    }
    ++s.iterations;

    if (o.damping == DampingMode::Marquardt)
      damping_ = lambda * ne.hessianDiagonal().cwiseMax(o.min_diagonal).cwiseMin(o.max_diagonal);
    else
      damping_.setConstant(lambda);
    ne.setDamping(damping_);

    // Each phase's end time is the next one's start (a clock read costs ~30 ns on this VM).
    t0 = Clock::now();
    const bool factorized = linear_solver_->factorize(ne.matrix());
    auto t1 = Clock::now();
    s.time_factorize += std::chrono::duration<double>(t1 - t0).count();
    bool solved = false;
    if (factorized) {
      rhs_ = -ne.gradient();
      solved = linear_solver_->solve(rhs_, step_);
      t0 = t1;
      t1 = Clock::now();
      s.time_solve += std::chrono::duration<double>(t1 - t0).count();
    }
    if (!solved) {
      // Not positive definite (or numerically broken): more damping makes it PD eventually.
      ++s.failed_factorizations;
      if (!raiseLambda()) break;
      continue;
    }

    if (step_.norm() <= o.step_tolerance * (x.norm() + o.step_tolerance)) {
      s.termination = TerminationReason::ConvergedStep;
      break;
    }

    trial_ = x + step_;
    t0 = t1;
    // The trial is linearised, not only evaluated: if it is accepted, that is the next
    // linearisation (each factor evaluated once per step instead of twice). A trial above
    // cost * (1 + tol) is rejected and not "converged" whatever its exact value, so its
    // evaluation may stop there (same decisions, less work on rejected steps).
    const double trial_cost = ne.linearizeTrial(trial_, cost * (1.0 + o.relative_tolerance));
    s.time_evaluate += secondsSince(t0);
    // Model decrease of the damped quadratic: 0.5 * (dx^T D dx - g^T dx) > 0 for a PD system.
    const double predicted =
        0.5 * (step_.dot(damping_.cwiseProduct(step_)) - step_.dot(ne.gradient()));

    if (std::isfinite(trial_cost) && trial_cost < cost) {
      // An inexact solve can make the model decrease non-positive; then trust the actual one.
      const double rho = predicted > 0.0 ? (cost - trial_cost) / predicted : 1.0;
      const double relative_decrease = (cost - trial_cost) / cost;
      x = trial_;
      ++s.accepted_steps;
      if (o.lambda_policy == LambdaPolicy::Nielsen) {
        const double t = 2.0 * rho - 1.0;
        lambda *= std::max(1.0 / 3.0, 1.0 - t * t * t);
        nu = 2.0;
      } else if (o.lambda_policy == LambdaPolicy::GainRatio) {
        // Trust-region thresholds (Nocedal & Wright, Algorithm 4.1): a poor ratio keeps the
        // damping, a fair one lowers it by half the usual factor (on the log scale).
        if (rho >= 0.75)
          lambda *= o.lambda_down;
        else if (rho >= 0.25)
          lambda *= std::sqrt(o.lambda_down);
      } else if (o.lambda_policy == LambdaPolicy::RejectedFloor) {
        // A good model forgets the rejection; a fair or poor one keeps lambda where it worked.
        if (rho >= 0.75) rejected_floor = 0.0;
        lambda = std::max(lambda * o.lambda_down, rejected_floor);
      } else {
        lambda *= o.lambda_down;
      }
      lambda = std::max(lambda, o.lambda_min);
      ne.acceptTrial();
      cost = trial_cost;
      if (o.record_history) s.cost_history.push_back(cost);
      if (relative_decrease < o.relative_tolerance) {
        s.termination = TerminationReason::ConvergedRelative;
        break;
      }
      done = convergedHere(cost);
    } else {
      // Both the model and the actual cost say no meaningful decrease is left: converged (this
      // is what ends a problem that is already at its optimum up to rounding).
      if (std::isfinite(trial_cost) && std::abs(cost - trial_cost) <= o.relative_tolerance * cost &&
          predicted <= o.relative_tolerance * cost) {
        s.termination = TerminationReason::ConvergedRelative;
        break;
      }
      if (!raiseLambda()) break;
    }
  }

  s.final_cost = cost;
  s.final_lambda = lambda;
  s.time_total = secondsSince(t_start);
  return s;
}

}  // namespace posh::solver
