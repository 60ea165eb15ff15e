#include "sfd/design/observer_design.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "gain_variables.hpp"
#include "pole_slots.hpp"
#include "sfd/design/nonsmooth_bfgs.hpp"
#include "sfd/error_dynamics.hpp"
#include "sfd/index_gradient.hpp"
#include "sfd/indices.hpp"
#include "sfd/residual_filter.hpp"
#include "sfd/stability.hpp"
#include "sfd/zero_assignment.hpp"

namespace sfd::design {

namespace {

/// The J design's starts: one search each, in the pole space or the gain
/// space, from seeded starting poles; the best certified J is kept.
class JSearch {
 public:
  /// `extra_start`: pole parameters of one more start after the seeded ones (none if empty).
  JSearch(const DynamicModel& model, double T, const FrequencyBand& dband, const DesignOptions& o, const MatrixXd& K1,
          double Jstar, std::vector<double> extra_start, int evaluations_before)
      : model_(model), T_(T), dband_(dband), o_(o), K1_(K1), K3_(choose_K3(model, K1, o.seed)), Jstar_(Jstar),
        n_(model.Al.rows()), m_(K1.rows()), p_(model.C.rows()), count_(n_ + m_), extra_start_(std::move(extra_start)) {
    progress_ = {0, o.starts + (extra_start_.empty() ? 0 : 1), evaluations_before,
                 std::numeric_limits<double>::infinity(), 0};
    if (p_ == 1) psi_ = std::make_unique<PoleSpaceIndex>(model, K1, dband, o.fault_band, T);
  }

  /// Runs every start (until stopped) into `res`; false when none was feasible.
  bool run(DesignResult& res) {
    bool have = false;
    const Eigen::VectorXcd plant_poles = Poles(model_.Al).values, zeros = Poles(K1_).values;
    for (int s = 0; s < progress_.starts; ++s) {
      if (stopped()) break;  // keep what the finished starts found
      progress_.start = s + 1;
      const auto start =
          s < o_.starts ? detail::start_parameters(plant_poles, zeros, o_.rho_max, s, o_.seed) : extra_start_;
      auto candidate = res.method == DesignMethod::PoleSpace ? pole_space(start)
                       : res.method == DesignMethod::GainSpace ? gain_space(start, s)
                                                               : gain_gradient(start, s);
      if (!candidate) continue;
      const auto idx = certified_index(*candidate, s);
      if (idx && idx->J < best_J_) {
        best_J_ = idx->J;
        res.gains = *candidate;
        res.best_start = s + 1;
        res.status = last_status_;
        if (!last_message_.empty()) res.message = last_message_;
        have = true;
      }
    }
    res.evaluations = progress_.evaluations;
    if (!have) {
      res.status = last_status_ == DesignStatus::Failed || last_status_ == DesignStatus::ForcedStop
                       ? last_status_
                       : DesignStatus::Infeasible;
      res.message = last_message_.empty() ? "no start reached a feasible design" : last_message_;
    }
    return have;
  }

  bool stopped() const { return o_.stop && o_.stop->load(); }
  int current_start() const { return progress_.start; }

 private:
  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }

  /// A search problem with the budget, reporting progress from `done_before` evaluations on.
  SearchProblem problem() {
    SearchProblem prob;
    prob.max_evaluations = o_.max_evaluations;
    prob.max_seconds = o_.max_seconds;
    prob.xtol_rel = o_.xtol_rel;
    prob.stop = o_.stop;
    prob.on_evaluation = report_from(progress_.evaluations);
    return prob;
  }

  std::function<void(int, double)> report_from(int done_before) {
    return [this, done_before](int evals, double best) {
      progress_.evaluations = done_before + evals;
      progress_.best_ratio = std::min(progress_.best_ratio, std::min(best, best_J_) / Jstar_);
      progress_.seconds = seconds();
      if (o_.progress) o_.progress(progress_);
    };
  }

  /// Gains for the poles that parameters x describe; on failure records why.
  std::optional<DynamicGains> place(const std::vector<double>& x, const char* what) {
    const auto r = detail::realise(model_, K1_, K3_, detail::poles_from_parameters(x, count_, o_.rho_max), o_.rho_max);
    if (r.placement.status == PlacementStatus::Placed) return r.gains;
    last_status_ = DesignStatus::Failed;
    last_message_ = what + r.placement.message;
    return std::nullopt;
  }

  /// The poles searched, J from the residual filter; the gains by placement.
  std::optional<DynamicGains> pole_space(const std::vector<double>& start) {
    SearchProblem prob = problem();
    prob.x0 = start;
    detail::add_pole_slots(prob, count_, o_.rho_max, 0.1, 0.2);
    prob.evaluate = [&](const std::vector<double>& x, double&) {
      return psi_->evaluate(detail::poles_from_parameters(x, count_, o_.rho_max)).J;
    };
    Outcome out = minimise_cobyla(prob);
    if (out.status == DesignStatus::Converged) {
      // COBYLA's simplex often collapses early on this non-smooth J; a second
      // run from its result with fresh, smaller steps costs little and helps.
      prob.x0 = out.x;
      for (double& st : prob.initial_step) st *= 0.2;
      const int first = out.evaluations;
      prob.on_evaluation = report_from(progress_.evaluations);
      prob.max_evaluations = std::max(1, o_.max_evaluations - first);
      Outcome polish = minimise_cobyla(prob);
      polish.evaluations += first;
      if (polish.f > out.f) polish.x = out.x, polish.f = out.f;
      out = polish;
    }
    last_status_ = out.status;
    last_message_ = out.message;
    const auto realised = place(out.x, "pole placement: ");
    if (!realised) return std::nullopt;
    return realised;
  }

  /// Start s of the gain-space searches: the gains that place the seeded starting poles.
  /// For several outputs they are placed for one combination y' = cᵀy of the outputs (c
  /// all-equal at the first start, seeded at the others): K2 = K2' cᵀ and K4 = K4' cᵀ give
  /// Ã the placed poles, so every start is feasible.
  std::optional<std::vector<double>> gain_start(const std::vector<double>& start, int s) {
    DynamicGains g0;
    if (p_ == 1) {
      const auto r0 = place(start, "no stabilising start: pole placement: ");
      if (!r0) return std::nullopt;
      g0 = *r0;
    } else {
      const auto r = detail::realise_for_outputs(model_, K1_, K3_, detail::poles_from_parameters(start, count_, o_.rho_max), o_.rho_max,
                                                 s, o_.seed);
      if (r.placement.status != PlacementStatus::Placed) {
        last_status_ = DesignStatus::Failed;
        last_message_ = "no stabilising start: pole placement for one combination of the outputs: " + r.placement.message;
        return std::nullopt;
      }
      g0 = r.gains;
    }
    std::vector<double> x(std::size_t(detail::gain_variable_count(n_, m_, p_)));
    detail::put_gains(g0.K2, g0.K3, g0.K4, x.data());
    return x;
  }

  /// The gains that the gain-space variables x = [K2; K3; K4] (each column-major) stand for.
  DynamicGains unpack(const std::vector<double>& x) const { return detail::gains_at(x.data(), K1_, n_, p_); }

  /// The gain-space gradient search from start s: nonsmooth BFGS on log J.
  std::optional<DynamicGains> gain_gradient(const std::vector<double>& start, int s) {
    const auto x0 = gain_start(start, s);
    if (!x0) return std::nullopt;
    SearchProblem prob = problem();
    prob.x0 = *x0;
    const auto report = prob.on_evaluation;
    prob.on_evaluation = [report](int evals, double best_log_J) { report(evals, std::exp(best_log_J)); };
    prob.evaluate_with_gradient = [&](const std::vector<double>& x, std::vector<double>& grad) {
      const auto e = error_dynamics(model_, unpack(x));
      const Poles poles(e.A);
      if (!(poles.spectral_radius <= o_.rho_max)) return std::numeric_limits<double>::infinity();
      const auto idx = performance_index(e, dband_, o_.fault_band, T_, poles, /*certify=*/false);
      if (!std::isfinite(idx.J) || !(idx.J > 0)) return std::numeric_limits<double>::infinity();
      GainGradient gr;
      log_J_gradient(model_, e, idx.hinf.omega, idx.hminus.omega, T_, gr);
      detail::put_gains(gr.K2, gr.K3, gr.K4, grad.data());
      return std::log(idx.J);  // the swept J; its gradient is that of the extremal frequencies' values
    };
    const Outcome out = minimise_nonsmooth_bfgs(prob);
    last_status_ = out.status;
    last_message_ = out.status == DesignStatus::Converged ? std::string() : out.message;
    if (!out.feasible) return std::nullopt;
    return unpack(out.x);
  }

  /// The paper's search: COBYLA over the entries of K2, K3, K4 from gain_start(),
  /// under ρ(Ã) ≤ ρmax.
  std::optional<DynamicGains> gain_space(const std::vector<double>& start, int s) {
    const auto x0 = gain_start(start, s);
    if (!x0) return std::nullopt;
    SearchProblem prob = problem();
    prob.x0 = *x0;
    for (double v : prob.x0) {
      const double scale = std::max(1.0, std::abs(v));
      prob.lower.push_back(v - 10 * scale);
      prob.upper.push_back(v + 10 * scale);
      prob.initial_step.push_back(std::max(0.02, 0.1 * std::abs(v)));
    }
    prob.has_constraint = true;
    prob.evaluate = [&](const std::vector<double>& x, double& c) {
      const auto e = error_dynamics(model_, unpack(x));
      const Poles poles(e.A);
      c = poles.spectral_radius - o_.rho_max;
      if (!strictly_stable(poles.spectral_radius)) return 1e10;
      return performance_index(e, dband_, o_.fault_band, T_, poles, /*certify=*/false).J;
    };
    const Outcome out = minimise_cobyla(prob);
    last_status_ = out.status;
    last_message_ = out.message;
    if (!out.feasible) return std::nullopt;
    return unpack(out.x);
  }

  /// The candidate's certified index, or none (with the reason recorded) when
  /// its ρ(Ã) exceeds ρmax or its J is not finite.
  std::optional<PerformanceIndex> certified_index(const DynamicGains& gains, int s) {
    const auto e = error_dynamics(model_, gains);
    const Poles poles(e.A);  // once per candidate: for ρ and for the index's grid
    const double rho = poles.spectral_radius;
    if (rho > o_.rho_max) {  // say why, or the result would only say "infeasible"
      last_status_ = DesignStatus::Failed;
      last_message_ = sfd::detail::text("start ", s + 1, ": the realised gains put rho(A~) at ", rho,
                                        ", above rho_max = ", o_.rho_max, " (pole placement lost accuracy)");
      return std::nullopt;
    }
    const auto idx = performance_index(e, dband_, o_.fault_band, T_, poles);
    if (!std::isfinite(idx.J)) {
      last_status_ = DesignStatus::Failed;
      last_message_ = sfd::detail::text("start ", s + 1, ": the realised design's J is not finite (H-inf,F ",
                                        idx.hinf.value, ", H-,F ", idx.hminus.value, ")");
      return std::nullopt;
    }
    return idx;
  }

  const DynamicModel& model_;
  const double T_;
  const FrequencyBand dband_;
  const DesignOptions& o_;
  const MatrixXd K1_, K3_;
  const double Jstar_;
  const Eigen::Index n_, m_, p_, count_;
  const std::vector<double> extra_start_;
  const std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
  std::unique_ptr<PoleSpaceIndex> psi_;
  DesignProgress progress_;
  double best_J_ = std::numeric_limits<double>::infinity();
  DesignStatus last_status_ = DesignStatus::Failed;
  std::string last_message_;
};

}  // namespace

DesignResult design_observer(const DynamicModel& model, double sample_time, DesignOptions options) {
  const double T = sample_time;
  const FrequencyBand dband = validate(options, T);
  if (options.max_seconds < 0) sfd::detail::raise("max_seconds", "must be >= 0, got ", options.max_seconds);
  const auto t0 = std::chrono::steady_clock::now();
  DesignResult res;
  res.frequencies = options.frequencies;
  const int copies = notch_copies(options.notches, model.C.rows());
  if (!options.frequencies.empty()) detail::check_notch_copies(model, copies);
  const MatrixXd K1 = zero_assignment_K1(options.frequencies, T, copies);
  check_fault_band(K1, options.fault_band, T);
  check_fault_reaches_output(model, options.fault_band, T);
  check_observable(model);
  const bool one_output = model.C.rows() == 1;
  res.method = one_output || options.method != DesignMethod::PoleSpace ? options.method : DesignMethod::GainGradient;
  if (!one_output && options.method == DesignMethod::PoleSpace)
    res.message = "pole-space design needs one output; used the gain-space gradient design";
  res.limit = design_limit(model, options.fault_band, T);

  // Monotone in the margin: the design at the next lower rung of rho_ladder is
  // feasible here too, so it is one more start, and kept where nothing beats it.
  double rung = 0;
  for (double r : rho_ladder)
    if (r < options.rho_max) rung = r;
  std::optional<DesignResult> tighter;  // (it started from the rung below it, and so on)
  if (rung > 0 && !(options.stop && options.stop->load())) {
    DesignOptions t = options;
    t.rho_max = rung;
    tighter = design_observer(model, T, t);
  }
  const bool have_tighter = tighter && tighter->gains.K4.size() > 0;
  const bool stopped_before = options.stop && options.stop->load();
  std::optional<JSearch> search;  // none once stopped: even its setup (choose_K3) takes seconds at 100+ states
  if (!stopped_before)
    search.emplace(model, T, dband, options, K1, res.limit.value,
                   have_tighter ? detail::parameters_from_poles(tighter->poles, options.rho_max) : std::vector<double>{},
                   tighter ? tighter->evaluations : 0);  // progress counts on from the tighter designs
  const bool found = search && search->run(res);
  if (!found && tighter) res.evaluations = tighter->evaluations;
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const bool stopped = stopped_before || search->stopped();
  if (found) certify(res, model, dband, options.fault_band, T, options.rho_max, res.limit);
  // (better beyond the certificates' accuracy: a tie keeps this margin's own design)
  if (have_tighter && (!found || tighter->index.J < res.index.J * (1 - 1e-9))) {
    const int evaluations = res.evaluations;
    const std::string note = res.message;
    res.gains = tighter->gains;
    res.status = tighter->status;
    res.best_start = tighter->best_start;
    res.message = sfd::detail::text("the design at rho_max = ", rung, " is kept: no start at ", options.rho_max,
                                    " improved on it", note.empty() ? "" : "; " + note);
    certify(res, model, dband, options.fault_band, T, options.rho_max, res.limit);
    res.evaluations = evaluations;
  } else if (!found) {
    if (stopped) {
      res.status = DesignStatus::ForcedStop;
      res.message = "stopped before any start reached a design";
    }
    return res;
  }
  if (stopped_before) {
    res.status = DesignStatus::ForcedStop;
    res.message = tighter->message;  // where in the tighter designs it stopped
  } else if (stopped) {
    res.status = DesignStatus::ForcedStop;
    res.message = sfd::detail::text("stopped during start ", search->current_start(), " of ", options.starts,
                                    " at rho_max = ", options.rho_max, "; the best design found so far is kept");
  }
  return res;
}

}  // namespace sfd::design
