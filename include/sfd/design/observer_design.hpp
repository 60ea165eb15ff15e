#pragma once
/// \file design/observer_design.hpp
/// Observer gain design (docs/method.md §4.2–4.5): K1 by zero assignment, then either
///  - the pole-space search (default for one output): the n + m poles of Ã,
///    radius ≤ ρmax by construction, J from the residual filter, gains by
///    pole placement; or
///  - the paper's gain-space search (eq 27): LN_COBYLA over K2, K3, K4 with
///    the constraint ρ(Ã) ≤ ρmax.
/// Several seeded starts; the best feasible design is kept; reproducible.

#include <atomic>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "../error_dynamics.hpp"
#include "../indices.hpp"
#include "../noise.hpp"
#include "../observer_synthesis.hpp"
#include "../residual_filter.hpp"
#include "../stability.hpp"
#include "../zero_assignment.hpp"
#include "nlopt_driver.hpp"

namespace sfd::design {

enum class DesignMethod { PoleSpace, GainSpace };

inline const char* to_string(DesignMethod m) { return m == DesignMethod::PoleSpace ? "pole" : "gain"; }

struct DesignProgress {
  int start = 0, starts = 0;   ///< current start (1-based) and how many
  int evaluations = 0;         ///< in all starts so far
  double best_ratio = 0;       ///< best J / J* so far (+∞ before a feasible point)
  double seconds = 0;
};

struct DesignOptions {
  DesignMethod method = DesignMethod::PoleSpace;  ///< GainSpace is used anyway for p > 1
  std::vector<double> frequencies;                ///< ω assigned by K1 [rad/s]
  std::optional<FrequencyBand> disturbance_band;  ///< Ωd; none: [0, π/T]
  FrequencyBand fault_band{0, 1};                 ///< Ωf [rad/s]
  double rho_max = 0.999;                         ///< stability margin: ρ(Ã) ≤ ρmax
  int starts = 8;
  std::uint64_t seed = 1;
  int max_evaluations = 3000;                     ///< per start
  double max_seconds = 0;                         ///< per start, 0: none
  double xtol_rel = 1e-7;
  const std::atomic<bool>* stop = nullptr;
  std::function<void(const DesignProgress&)> progress;  ///< called after every evaluation
};

struct DesignResult {
  DesignMethod method = DesignMethod::PoleSpace;
  DesignStatus status = DesignStatus::Failed;
  std::string message;
  DynamicGains gains;
  std::vector<double> frequencies;  ///< assigned by K1 [rad/s]
  Eigen::VectorXcd poles;           ///< eig(Ã) of the realised gains
  PerformanceIndex index;           ///< certified, from the realised gains
  BandExtremum limit;               ///< J* (docs/method.md §4.4), certified
  std::string no_bound;             ///< why J* bounds nothing here; "" where it is a bound
  double ratio = 0;                 ///< J / J*; NaN where J* is no bound
  std::vector<std::string> warnings;  ///< what a user should know before trusting the design
  double spectral_radius = 0;       ///< ρ(Ã)
  int evaluations = 0;
  int best_start = 0;
  double seconds = 0;
};

namespace detail {

/// The search variables describe the n + m poles in slots of two, inside the
/// disc |λ| ≤ ρmax by construction: a slot (c, t) with c ∈ [−ρmax, ρmax] and
/// t ∈ [−1, 1] is the complex pair c ± j t √(ρmax² − c²) for t ≥ 0, or the real
/// pair c ± |t| (ρmax − |c|) for t < 0 (continuous through the double root at
/// t = 0). An odd n + m adds one real pole c. Unlike radius/angle pairs, this
/// reaches two distinct real poles, which a plant's own real modes often want.
inline Eigen::VectorXcd poles_from_parameters(const std::vector<double>& x, Eigen::Index count, double rho_max) {
  Eigen::VectorXcd p(count);
  Eigen::Index at = 0;
  std::size_t i = 0;
  for (; at + 1 < count; at += 2, i += 2) {
    const double c = x[i], t = x[i + 1];
    if (t >= 0) {
      const double w = t * std::sqrt(std::max(0.0, rho_max * rho_max - c * c));
      p(at) = {c, w};
      p(at + 1) = {c, -w};
    } else {
      const double w = -t * (rho_max - std::abs(c));
      p(at) = c + w;
      p(at + 1) = c - w;
    }
  }
  if (at < count) p(at) = x[i];
  return p;
}

/// The inverse of poles_from_parameters for a conjugate-closed set inside the
/// disc: complex pairs first, then the real poles paired in sorted order.
inline std::vector<double> parameters_from_poles(const Eigen::VectorXcd& poles, double rho_max) {
  std::vector<std::complex<double>> upper;
  std::vector<double> real;
  for (Eigen::Index i = 0; i < poles.size(); ++i) {
    std::complex<double> l = poles(i);
    if (std::abs(l) > rho_max) l *= rho_max / std::abs(l);
    if (std::abs(l.imag()) <= 1e-12) real.push_back(l.real());
    else if (l.imag() > 0) upper.push_back(l);
  }
  std::sort(real.begin(), real.end());
  std::vector<double> x;
  for (const auto& l : upper) {
    const double w = std::sqrt(std::max(1e-300, rho_max * rho_max - l.real() * l.real()));
    x.push_back(l.real());
    x.push_back(std::min(1.0, l.imag() / w));
  }
  std::size_t i = 0;
  for (; i + 1 < real.size(); i += 2) {
    const double c = 0.5 * (real[i] + real[i + 1]), h = 0.5 * (real[i + 1] - real[i]);
    x.push_back(c);
    x.push_back(-std::min(1.0, h / std::max(1e-300, rho_max - std::abs(c))));
  }
  if (i < real.size()) x.push_back(real[i]);
  return x;
}

/// Starting poles. Start 0 is the notch: the plant's own poles and the
/// assigned zeros pulled inside to radius 0.9, so that R(z) is flat but for
/// notches at the assigned frequencies. Later starts pull the zeros in to a
/// seeded random radius in [0.5, 0.95] and jitter every pole.
inline std::vector<double> start_parameters(const Eigen::VectorXcd& plant_poles, const Eigen::VectorXcd& assigned,
                                            double rho_max, int start, std::uint64_t seed) {
  UniformNoise rng(seed * 1000003ull + std::uint64_t(start));
  const double pull = start == 0 ? 0.9 : 0.5 + 0.45 * rng.unit();
  Eigen::VectorXcd p(plant_poles.size() + assigned.size());
  p << plant_poles, pull * assigned;
  std::vector<double> x = parameters_from_poles(p, rho_max);
  if (start > 0)
    for (std::size_t i = 0; i < x.size(); ++i) {
      const bool spread = i % 2 == 1;  // (c, t) slots; a trailing odd entry is a real pole c
      const double lo = spread ? -1.0 : -rho_max, hi = spread ? 1.0 : rho_max;
      x[i] = std::min(hi, std::max(lo, x[i] + 0.1 * (rng.unit() - 0.5) * (hi - lo)));
    }
  return x;
}

/// What a user should know before trusting a design: a margin reached, a band
/// that leaves the faults' frequencies to the disturbances, an index the
/// level-set test could not certify.
inline std::vector<std::string> design_warnings(const PerformanceIndex& index, double rho, double rho_max,
                                                const FrequencyBand& disturbance_band, const FrequencyBand& fault_band) {
  using sfd::detail::text;
  std::vector<std::string> w;
  if (fault_band.low < disturbance_band.low || fault_band.high > disturbance_band.high)
    w.push_back(text("the disturbance band [", disturbance_band.low, ", ", disturbance_band.high,
                     "] rad/s does not cover the fault band [", fault_band.low, ", ", fault_band.high,
                     "] rad/s: disturbances at the faults' frequencies are not counted, so a small J promises "
                     "nothing about false alarms"));
  if (rho >= 1 - 1e-3)
    w.push_back(text("rho(A~) = ", rho, " is within 1e-3 of 1: the residual rings for about ",
                     std::lround(1 / (1 - rho)), " samples after every change, and alarms outlast faults"));
  else if (rho >= rho_max - 1e-3)
    w.push_back(text("rho(A~) = ", rho, " is at the margin rho_max = ", rho_max,
                     ": the search pressed against it; a larger rho_max may lower J, at a slower residual"));
  for (const auto* e : {&index.hinf, &index.hminus})
    if (!e->certified && e->status == ExtremumStatus::Converged)
      w.push_back(text(e == &index.hinf ? "H-inf,F" : "H-,F",
                       " could not be certified by the level-set test; the value shown is a sweep's"));
  return w;
}

inline void validate_options(const DesignOptions& o, double T) {
  check_rho_max(o.rho_max);
  if (o.starts < 1) sfd::detail::raise("starts", "must be >= 1, got ", o.starts);
  if (o.max_evaluations < 1) sfd::detail::raise("max_evaluations", "must be >= 1, got ", o.max_evaluations);
  if (o.max_seconds < 0) sfd::detail::raise("max_seconds", "must be >= 0, got ", o.max_seconds);
  o.fault_band.validate(T, "fault_band");
  if (o.frequencies.empty()) sfd::detail::raise("frequencies", "no frequency to assign (give at least one)");
}

/// Realises gains for requested poles; nudges coincident poles apart if needed.
template <typename Dims>
RealisedGains realise(const NominalModel<double, Dims>& model, const MatrixXd& K1, const MatrixXd& K3,
                      Eigen::VectorXcd poles) {
  RealisedGains g = gains_from_poles(model, K1, K3, poles);
  for (double nudge : {1e-6, 1e-4, 1e-3}) {
    if (g.placement.status != PlacementStatus::Inaccurate) break;
    Eigen::VectorXcd moved = poles;
    for (Eigen::Index i = 0; i < poles.size(); ++i) {
      // Pull each pole in by its own small factor; conjugates move together.
      const Eigen::Index slot = poles(i).imag() < 0 ? i - 1 : i;
      moved(i) = poles(i) * (1 - nudge * double(slot + 1));
    }
    g = gains_from_poles(model, K1, K3, moved);
  }
  return g;
}

}  // namespace detail

/// Designs the observer gains for a plant's base model. sample_time is T.
/// Throws sfd::Error for bad options (ρmax outside (0, 1), no frequency, an
/// empty band, a budget of zero, an assigned frequency in the fault band) and
/// for an unobservable (Al, C). Numerical outcomes are in result.status.
template <typename Dims>
DesignResult design_observer(const NominalModel<double, Dims>& model, double sample_time, DesignOptions options) {
  const double T = sample_time;
  const FrequencyBand dband = options.disturbance_band.value_or(FrequencyBand::full(T));
  dband.validate(T, "disturbance_band");
  detail::validate_options(options, T);
  const auto t0 = std::chrono::steady_clock::now();
  auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };

  DesignResult res;
  res.frequencies = options.frequencies;
  const MatrixXd K1 = zero_assignment_K1(options.frequencies, T);
  check_fault_band(K1, options.fault_band, T);
  check_fault_reaches_output(model, options.fault_band, T);
  if (!is_observable(model.Al, model.C))
    sfd::detail::raise("plant", "(Al, C) is not observable: some mode of the base model never reaches y, so no "
                                "observer can assign its poles");
  const bool one_output = model.C.rows() == 1;
  res.method = one_output ? options.method : DesignMethod::GainSpace;
  if (!one_output && options.method == DesignMethod::PoleSpace)
    res.message = "pole-space design needs one output; used the gain-space design";
  res.limit = design_limit(model, options.fault_band, T);
  const double Jstar = res.limit.value;

  const Eigen::Index n = model.Al.rows(), m = K1.rows(), p = model.C.rows(), count = n + m;
  const MatrixXd K3_start = choose_K3(model, K1, options.seed);
  DesignProgress progress{0, options.starts, 0, std::numeric_limits<double>::infinity(), 0};
  double best_J = std::numeric_limits<double>::infinity();
  DynamicGains best_gains;
  bool have = false;
  DesignStatus last_status = DesignStatus::Failed;
  std::string last_message;

  std::unique_ptr<PoleSpaceIndex> psi;
  if (one_output) psi = std::make_unique<PoleSpaceIndex>(model, K1, dband, options.fault_band, T);

  for (int s = 0; s < options.starts; ++s) {
    if (options.stop && options.stop->load()) break;  // keep what the finished starts found
    progress.start = s + 1;
    const auto start_poles = detail::start_parameters(Poles(model.Al).values, Poles(K1).values, options.rho_max, s,
                                                      options.seed);
    SearchProblem prob;
    prob.max_evaluations = options.max_evaluations;
    prob.max_seconds = options.max_seconds;
    prob.xtol_rel = options.xtol_rel;
    prob.stop = options.stop;
    // Progress of one optimiser run that began after `done_before` evaluations.
    auto report_from = [&](int done_before) {
      return [&, done_before](int evals, double best) {
        progress.evaluations = done_before + evals;
        progress.best_ratio = std::min(progress.best_ratio, std::min(best, best_J) / Jstar);
        progress.seconds = seconds();
        if (options.progress) options.progress(progress);
      };
    };
    prob.on_evaluation = report_from(progress.evaluations);
    // Gains for the poles that parameters x describe; on failure records why.
    auto place = [&](const std::vector<double>& x, const char* what) -> std::optional<DynamicGains> {
      const auto r = detail::realise(model, K1, K3_start, detail::poles_from_parameters(x, count, options.rho_max));
      if (r.placement.status == PlacementStatus::Placed) return r.gains;
      last_status = DesignStatus::Failed;
      last_message = what + r.placement.message;
      return std::nullopt;
    };
    DynamicGains candidate;
    Eigen::VectorXcd requested;  // the poles asked of the placement (pole space)
    if (res.method == DesignMethod::PoleSpace) {
      prob.x0 = start_poles;
      for (Eigen::Index k = 0; k + 1 < count; k += 2) {
        prob.lower.insert(prob.lower.end(), {-options.rho_max, -1.0});
        prob.upper.insert(prob.upper.end(), {options.rho_max, 1.0});
        prob.initial_step.insert(prob.initial_step.end(), {0.1, 0.2});
      }
      if (count % 2) {
        prob.lower.push_back(-options.rho_max);
        prob.upper.push_back(options.rho_max);
        prob.initial_step.push_back(0.1);
      }
      prob.evaluate = [&](const std::vector<double>& x, double&) {
        return psi->evaluate(detail::poles_from_parameters(x, count, options.rho_max)).J;
      };
      Outcome out = minimise_cobyla(prob);
      if (out.status == DesignStatus::Converged) {
        // COBYLA's simplex often collapses early on this non-smooth J; a second
        // run from its result with fresh, smaller steps costs little and helps.
        prob.x0 = out.x;
        for (double& s : prob.initial_step) s *= 0.2;
        const int first = out.evaluations;
        prob.on_evaluation = report_from(progress.evaluations);
        prob.max_evaluations = std::max(1, options.max_evaluations - first);
        Outcome polish = minimise_cobyla(prob);
        polish.evaluations += first;
        if (polish.f > out.f) polish.x = out.x, polish.f = out.f;
        out = polish;
      }
      last_status = out.status;
      last_message = out.message;
      const auto realised = place(out.x, "pole placement: ");
      if (!realised) continue;
      candidate = *realised;
      requested = detail::poles_from_parameters(out.x, count, options.rho_max);
    } else {
      // Gain space: start from placed poles, search the entries of K2, K3, K4.
      DynamicGains g0;
      if (one_output) {
        const auto r0 = place(start_poles, "no stabilising start: pole placement: ");
        if (!r0) continue;
        g0 = *r0;
      } else {
        g0.K1 = K1;
        g0.K2 = MatrixXd::Zero(m, p);
        g0.K3 = K3_start;
        g0.K4 = MatrixXd::Zero(n, p);  // stable when Al is
      }
      auto unpack = [&](const std::vector<double>& x) {
        DynamicGains g;
        g.K1 = K1;
        g.K2 = Eigen::Map<const MatrixXd>(x.data(), m, p);
        g.K3 = Eigen::Map<const MatrixXd>(x.data() + m * p, n, m);
        g.K4 = Eigen::Map<const MatrixXd>(x.data() + m * p + n * m, n, p);
        return g;
      };
      auto pack = [&](const DynamicGains& g) {
        std::vector<double> x(g.K2.data(), g.K2.data() + g.K2.size());
        x.insert(x.end(), g.K3.data(), g.K3.data() + g.K3.size());
        x.insert(x.end(), g.K4.data(), g.K4.data() + g.K4.size());
        return x;
      };
      prob.x0 = pack(g0);
      for (double v : prob.x0) {
        const double scale = std::max(1.0, std::abs(v));
        prob.lower.push_back(v - 10 * scale);
        prob.upper.push_back(v + 10 * scale);
        prob.initial_step.push_back(std::max(0.02, 0.1 * std::abs(v)));
      }
      prob.has_constraint = true;
      prob.evaluate = [&](const std::vector<double>& x, double& c) {
        const auto e = error_dynamics(model, unpack(x));
        const Poles poles(e.A);
        c = poles.spectral_radius - options.rho_max;
        if (!strictly_stable(poles.spectral_radius)) return 1e10;
        return performance_index(e, dband, options.fault_band, T, poles, /*certify=*/false).J;
      };
      const Outcome out = minimise_cobyla(prob);
      last_status = out.status;
      last_message = out.message;
      if (!out.feasible) continue;
      candidate = unpack(out.x);
    }
    auto e = error_dynamics(model, candidate);
    Poles poles(e.A);  // once per candidate: for ρ and for the index's grid
    double rho = poles.spectral_radius;
    if (rho > options.rho_max * (1 + 1e-9) && requested.size() > 0) {
      // Placement of poles pressed against ρmax can land a little outside: ask
      // once more for the poles pulled in by that excess (and a margin).
      const auto again = detail::realise(model, K1, K3_start, requested * (options.rho_max / rho) * (1 - 1e-6));
      if (again.placement.status == PlacementStatus::Placed) {
        const auto e2 = error_dynamics(model, again.gains);
        Poles poles2(e2.A);
        if (poles2.spectral_radius <= options.rho_max * (1 + 1e-9))
          candidate = again.gains, e = e2, rho = poles2.spectral_radius, poles = poles2;
      }
    }
    if (rho > options.rho_max * (1 + 1e-9)) {  // say why, or the result would only say "infeasible"
      last_status = DesignStatus::Failed;
      last_message = sfd::detail::text("start ", s + 1, ": the realised gains put rho(A~) at ", rho,
                                       ", above rho_max = ", options.rho_max, " (pole placement lost accuracy)");
      continue;
    }
    const auto idx = performance_index(e, dband, options.fault_band, T, poles);
    if (!std::isfinite(idx.J)) {
      last_status = DesignStatus::Failed;
      last_message = sfd::detail::text("start ", s + 1, ": the realised design's J is not finite (H-inf,F ",
                                       idx.hinf.value, ", H-,F ", idx.hminus.value, ")");
      continue;
    }
    if (idx.J < best_J) {
      best_J = idx.J;
      best_gains = candidate;
      res.best_start = s + 1;
      res.status = last_status;
      if (!last_message.empty()) res.message = last_message;
      have = true;
    }
  }
  res.evaluations = progress.evaluations;
  res.seconds = seconds();
  const bool stopped = options.stop && options.stop->load();
  if (!have) {
    res.status = last_status == DesignStatus::Failed || last_status == DesignStatus::ForcedStop ? last_status
                                                                                                  : DesignStatus::Infeasible;
    res.message = last_message.empty() ? "no start reached a feasible design" : last_message;
    return res;
  }
  res.gains = best_gains;
  const auto e = error_dynamics(model, best_gains);
  const Poles poles(e.A);
  res.poles = poles.values;
  res.spectral_radius = poles.spectral_radius;
  res.index = performance_index(e, dband, options.fault_band, T, poles);
  res.no_bound = bound_missing(p, dband, options.fault_band);
  res.ratio = bound_ratio(res.index, res.limit, res.no_bound);
  res.warnings = detail::design_warnings(res.index, res.spectral_radius, options.rho_max, dband,
                                         options.fault_band);
  if (stopped) {
    res.status = DesignStatus::ForcedStop;
    res.message = "stopped during start " + std::to_string(progress.start) + " of " + std::to_string(options.starts) +
                  "; the best design found so far is kept";
  }
  return res;
}

}  // namespace sfd::design
