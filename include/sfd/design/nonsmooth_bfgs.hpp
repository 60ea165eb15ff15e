#pragma once
/// \file design/nonsmooth_bfgs.hpp
/// BFGS with a weak Wolfe line search, for objectives that are smooth almost everywhere
/// but not at their minimisers (a maximum over frequencies, as H∞,F is): Lewis and
/// Overton, "Nonsmooth optimization via quasi-Newton methods", Math. Programming 141
/// (2013). The full inverse Hessian is kept (it becomes ill-conditioned along the
/// nonsmooth directions, which is how the method makes progress there). A point where
/// the objective is +∞ (outside a constraint, e.g. ρ(Ã) > ρmax) is simply rejected by the
/// line search, so a feasible start stays feasible.

#include "nlopt_driver.hpp"

namespace sfd::design {

/// Minimises problem.evaluate_with_gradient from problem.x0 (which must give a finite
/// value), with its budget, time limit and stop flag. Ends converged when the line search
/// can make no progress (at a kink or a minimum), a step is shorter than
/// problem.xtol_rel·max(1, ‖x‖), or f has fallen by less than 1e-12 relative over 10
/// iterations; never throws for what the objective does.
Outcome minimise_nonsmooth_bfgs(const SearchProblem& problem);

}  // namespace sfd::design
