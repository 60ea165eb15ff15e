#include "sfd/design/observer_design.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>

#include "pole_slots.hpp"
#include "sfd/error_dynamics.hpp"
#include "sfd/indices.hpp"
#include "sfd/residual_filter.hpp"
#include "sfd/stability.hpp"
#include "sfd/zero_assignment.hpp"

namespace sfd::design {

DesignResult design_observer(const DynamicModel& model, double sample_time, DesignOptions options) {
  const double T = sample_time;
  const FrequencyBand dband = validate(options, T);
  if (options.max_seconds < 0) sfd::detail::raise("max_seconds", "must be >= 0, got ", options.max_seconds);
  const auto t0 = std::chrono::steady_clock::now();
  auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };

  DesignResult res;
  res.frequencies = options.frequencies;
  const MatrixXd K1 = zero_assignment_K1(options.frequencies, T);
  check_fault_band(K1, options.fault_band, T);
  check_fault_reaches_output(model, options.fault_band, T);
  check_observable(model);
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
      detail::add_pole_slots(prob, count, options.rho_max, 0.1, 0.2);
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
  certify(res, model, dband, options.fault_band, T, options.rho_max, res.limit);
  if (stopped) {
    res.status = DesignStatus::ForcedStop;
    res.message = "stopped during start " + std::to_string(progress.start) + " of " + std::to_string(options.starts) +
                  "; the best design found so far is kept";
  }
  return res;
}

}  // namespace sfd::design
