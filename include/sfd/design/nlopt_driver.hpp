#pragma once
/// \file design/nlopt_driver.hpp
/// Guarded NLopt runs (LN_COBYLA, and LD_LBFGS with a gradient) (compiled in sfd::design, so that only it sees NLopt): keeps the best *feasible* point evaluated
/// (not NLopt's last one), reports an infeasible end as infeasible whatever
/// NLopt says, turns roundoff-limited / forced stop into outcomes, and never
/// lets an exception or a NaN from the objective cross NLopt's C layer.

#include <atomic>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace sfd::design {

/// How a design run ended.
enum class DesignStatus {
  Converged,        ///< the optimiser met its tolerance
  MaxEvaluations,   ///< the evaluation budget ran out (the best feasible point is kept)
  MaxTime,          ///< the time budget ran out
  RoundoffLimited,  ///< no further progress possible in floating point
  ForcedStop,       ///< stopped by the caller (stop flag)
  Infeasible,       ///< no evaluated point met the constraint
  Failed,           ///< the objective threw, or NLopt failed; see message
};

inline const char* to_string(DesignStatus s) {
  switch (s) {
    case DesignStatus::Converged: return "converged";
    case DesignStatus::MaxEvaluations: return "evaluation budget reached";
    case DesignStatus::MaxTime: return "time budget reached";
    case DesignStatus::RoundoffLimited: return "roundoff-limited";
    case DesignStatus::ForcedStop: return "stopped";
    case DesignStatus::Infeasible: return "infeasible";
    case DesignStatus::Failed: return "failed";
  }
  return "?";
}

/// A bound-constrained problem with at most one inequality constraint c(x) ≤ 0.
struct SearchProblem {
  /// Returns f(x) and sets `constraint`; may throw (reported as Failed).
  std::function<double(const std::vector<double>& x, double& constraint)> evaluate;
  /// For minimise_lbfgs (no constraint): returns f(x) and sets `gradient` (sized as x); may throw.
  std::function<double(const std::vector<double>& x, std::vector<double>& gradient)> evaluate_with_gradient;
  bool has_constraint = false;
  std::vector<double> x0, lower, upper, initial_step;
  int max_evaluations = 1000;
  double max_seconds = 0;   ///< 0: no time limit
  double xtol_rel = 1e-8;
  const std::atomic<bool>* stop = nullptr;                 ///< set to stop cleanly
  std::function<void(int evaluations, double best)> on_evaluation;  ///< progress
};

struct Outcome {
  std::vector<double> x;  ///< best feasible point (or best point if none was feasible)
  double f = std::numeric_limits<double>::infinity();
  bool feasible = false;
  DesignStatus status = DesignStatus::Failed;
  int evaluations = 0;
  std::string message;
};

/// Minimises problem.evaluate with LN_COBYLA under the bounds and constraint.
/// Never throws for anything the objective does; throws std::invalid_argument
/// only for inconsistent problem sizes.
Outcome minimise_cobyla(const SearchProblem& problem);

/// Minimises problem.evaluate_with_gradient with LD_LBFGS (limited-memory
/// quasi-Newton) under the bounds, with the same guarantees; the initial steps
/// and the constraint are not used. Stops at xtol_rel or when f changes by
/// less than 1e-9 relative.
Outcome minimise_lbfgs(const SearchProblem& problem);

}  // namespace sfd::design
