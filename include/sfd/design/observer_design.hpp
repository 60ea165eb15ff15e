#pragma once
/// \file design/observer_design.hpp
/// Observer gain design (docs/method.md §4.2–4.5): K1 by zero assignment, then either
///  - the pole-space search (default for one output): the n + m poles of Ã,
///    radius ≤ ρmax by construction, J from the residual filter, gains by
///    pole placement; or
///  - the paper's gain-space search (eq 27): LN_COBYLA over K2, K3, K4 with
///    the constraint ρ(Ã) ≤ ρmax; or
///  - the gain-space gradient search: nonsmooth BFGS on log J over K2, K3, K4, with
///    ∇ log J from the extremal frequencies (index_gradient.hpp), ρ(Ã) ≤ ρmax kept by
///    rejecting any step beyond it (docs/method.md §4.6). Any number of outputs.
/// Several seeded starts, and the design at the next tighter margin of
/// rho_ladder; the best feasible design is kept; reproducible.
/// Compiled once, over run-time sizes, in the sfd::design library.

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "../band.hpp"
#include "../plant.hpp"
#include "design_base.hpp"

namespace sfd::design {

enum class DesignMethod { PoleSpace, GainSpace, GainGradient };

inline const char* to_string(DesignMethod m) {
  return m == DesignMethod::PoleSpace ? "pole" : m == DesignMethod::GainSpace ? "gain" : "gain-gradient";
}

/// A design at ρmax also starts from the design at the largest of these below
/// it (itself designed so), and keeps that one where no start improves on it:
/// over these margins J never gets worse as ρmax grows.
inline constexpr double rho_ladder[] = {0.99, 0.995, 0.998, 0.999, 0.9995, 0.9998, 0.9999};

struct DesignProgress {
  int start = 0, starts = 0;   ///< current start (1-based) and how many
  int evaluations = 0;         ///< in all starts so far
  double best_ratio = 0;       ///< best J / J* so far (+∞ before a feasible point)
  double seconds = 0;
};

struct DesignOptions : SearchOptions {
  DesignMethod method = DesignMethod::PoleSpace;  ///< for p > 1, PoleSpace becomes GainGradient
  double max_seconds = 0;                         ///< per start, 0: none
  double xtol_rel = 1e-7;
  std::function<void(const DesignProgress&)> progress;  ///< called after every evaluation
};

struct DesignResult : DesignReport {
  DesignMethod method = DesignMethod::PoleSpace;
  std::vector<double> frequencies;  ///< assigned by K1 [rad/s]
};

/// Designs the observer gains for a plant's base model. sample_time is T.
/// Throws sfd::Error for bad options (ρmax outside (0, 1), no frequency, an
/// empty band, a budget of zero, an assigned frequency in the fault band) and
/// for an unobservable (Al, C). Numerical outcomes are in result.status.
DesignResult design_observer(const DynamicModel& model, double sample_time, DesignOptions options);

/// The same for a model with compile-time sizes.
template <typename Dims>
DesignResult design_observer(const NominalModel<double, Dims>& model, double sample_time, DesignOptions options) {
  return design_observer(dynamic_model(model), sample_time, std::move(options));
}

}  // namespace sfd::design
