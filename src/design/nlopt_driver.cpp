#include "sfd/design/nlopt_driver.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <stdexcept>

#include <nlopt.hpp>

namespace sfd::design {

namespace {

/// What the callbacks share. COBYLA asks for f and c at the same x in turn,
/// so one evaluation serves both.
struct Run {
  const SearchProblem* problem;
  nlopt::opt* opt;
  std::vector<double> last_x;
  double last_f = 0, last_c = 0;
  Outcome best;
  std::vector<double> best_infeasible_x;
  double best_infeasible_c = std::numeric_limits<double>::infinity();
  std::string error;
  bool stopped = false;
  bool roundoff = false;
  std::vector<double> gradient;

  void evaluate(const double* x, double* grad = nullptr) {
    const std::size_t n = problem->x0.size();
    if (!grad && !last_x.empty() && std::equal(x, x + n, last_x.begin())) return;
    last_x.assign(x, x + n);
    constexpr double huge = 1e30;  // finite, so COBYLA's linear models stay defined
    if (problem->stop && problem->stop->load()) {
      stopped = true;
      last_f = last_c = huge;
      opt->force_stop();
      return;
    }
    double c = 0, f = huge;
    try {
      if (grad) {
        gradient.assign(n, 0.0);
        f = problem->evaluate_with_gradient(last_x, gradient);
        for (std::size_t i = 0; i < n; ++i) {
          if (!std::isfinite(gradient[i])) f = huge;
          grad[i] = std::isfinite(gradient[i]) ? gradient[i] : 0.0;
        }
      } else {
        f = problem->evaluate(last_x, c);
      }
    } catch (const nlopt::roundoff_limited&) {  // an objective may say so itself
      roundoff = true;
      opt->force_stop();
      f = c = huge;
    } catch (const std::exception& e) {
      error = e.what();
      opt->force_stop();
      f = c = huge;
    } catch (...) {
      error = "unknown exception in the objective";
      opt->force_stop();
      f = c = huge;
    }
    if (!std::isfinite(f)) f = huge;
    if (!problem->has_constraint) c = 0;
    if (!std::isfinite(c)) c = huge;
    last_f = f;
    last_c = c;
    ++best.evaluations;
    if (c <= 0 && f < best.f) {
      best.f = f;
      best.x = last_x;
      best.feasible = true;
    } else if (!best.feasible && c < best_infeasible_c) {
      best_infeasible_c = c;
      best_infeasible_x = last_x;
    }
    if (problem->on_evaluation) problem->on_evaluation(best.evaluations, best.f);
  }

  static double objective(unsigned, const double* x, double* grad, void* data) {
    auto* r = static_cast<Run*>(data);
    r->evaluate(x, grad);
    return r->last_f;
  }
  static double constraint(unsigned, const double* x, double*, void* data) {
    auto* r = static_cast<Run*>(data);
    r->evaluate(x);
    return r->last_c;
  }
};

/// Runs `opt` from the problem's start (clipped to the bounds) and turns how it
/// ended, and what the objective did, into an Outcome.
Outcome run_to_end(nlopt::opt& opt, Run& run, const SearchProblem& problem) {
  const std::size_t n = problem.x0.size();
  std::vector<double> x = problem.x0;
  for (std::size_t i = 0; i < n; ++i) x[i] = std::min(std::max(x[i], problem.lower[i]), problem.upper[i]);
  double f = 0;
  DesignStatus status = DesignStatus::Failed;
  std::string message;
  try {
    switch (opt.optimize(x, f)) {
      case nlopt::MAXEVAL_REACHED: status = DesignStatus::MaxEvaluations; break;
      case nlopt::MAXTIME_REACHED: status = DesignStatus::MaxTime; break;
      default: status = DesignStatus::Converged; break;
    }
  } catch (const nlopt::roundoff_limited&) {
    status = DesignStatus::RoundoffLimited;
  } catch (const nlopt::forced_stop&) {
    status = DesignStatus::ForcedStop;
  } catch (const std::exception& e) {
    status = DesignStatus::Failed;
    message = std::string("NLopt: ") + e.what();
  }
  if (!run.error.empty()) {
    status = DesignStatus::Failed;
    message = "the objective threw: " + run.error;
  } else if (run.stopped) {
    status = DesignStatus::ForcedStop;
  } else if (run.roundoff) {
    status = DesignStatus::RoundoffLimited;
  }
  Outcome out = run.best;
  out.message = message;
  out.status = status;
  if (!out.feasible) {
    out.x = run.best_infeasible_x.empty() ? problem.x0 : run.best_infeasible_x;
    if (status != DesignStatus::Failed) out.status = DesignStatus::Infeasible;
    if (out.message.empty()) out.message = "no evaluated point met the constraint";
  }
  return out;
}

}  // namespace

Outcome minimise_cobyla(const SearchProblem& problem) {
  const std::size_t n = problem.x0.size();
  if (n == 0 || problem.lower.size() != n || problem.upper.size() != n || problem.initial_step.size() != n)
    throw std::invalid_argument("minimise_cobyla: x0, bounds and steps must have the same non-zero size");
  if (problem.max_evaluations < 1) throw std::invalid_argument("minimise_cobyla: max_evaluations must be >= 1");
  nlopt::opt opt(nlopt::LN_COBYLA, unsigned(n));
  Run run{&problem, &opt, {}, 0, 0, {}, {}, std::numeric_limits<double>::infinity(), {}, false, false, {}};
  opt.set_lower_bounds(problem.lower);
  opt.set_upper_bounds(problem.upper);
  opt.set_initial_step(problem.initial_step);
  opt.set_maxeval(problem.max_evaluations);
  if (problem.max_seconds > 0) opt.set_maxtime(problem.max_seconds);
  opt.set_xtol_rel(problem.xtol_rel);
  opt.set_min_objective(&Run::objective, &run);
  if (problem.has_constraint) opt.add_inequality_constraint(&Run::constraint, &run, 0.0);

  return run_to_end(opt, run, problem);
}

Outcome minimise_lbfgs(const SearchProblem& problem) {
  const std::size_t n = problem.x0.size();
  if (n == 0 || problem.lower.size() != n || problem.upper.size() != n)
    throw std::invalid_argument("minimise_lbfgs: x0 and bounds must have the same non-zero size");
  if (problem.max_evaluations < 1) throw std::invalid_argument("minimise_lbfgs: max_evaluations must be >= 1");
  if (!problem.evaluate_with_gradient) throw std::invalid_argument("minimise_lbfgs: no gradient");
  nlopt::opt opt(nlopt::LD_LBFGS, unsigned(n));
  Run run{&problem, &opt, {}, 0, 0, {}, {}, std::numeric_limits<double>::infinity(), {}, false, false, {}};
  opt.set_lower_bounds(problem.lower);
  opt.set_upper_bounds(problem.upper);
  opt.set_maxeval(problem.max_evaluations);
  if (problem.max_seconds > 0) opt.set_maxtime(problem.max_seconds);
  opt.set_xtol_rel(problem.xtol_rel);
  opt.set_ftol_rel(1e-9);
  opt.set_min_objective(&Run::objective, &run);
  return run_to_end(opt, run, problem);
}

}  // namespace sfd::design
