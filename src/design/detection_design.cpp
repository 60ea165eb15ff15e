#include "sfd/design/detection_design.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <complex>
#include <limits>
#include <mutex>
#include <optional>
#include <string>
#include <utility>

#include "gain_variables.hpp"
#include "pole_slots.hpp"
#include "sfd/design/nonsmooth_bfgs.hpp"
#include "sfd/error_dynamics.hpp"
#include "sfd/indices.hpp"
#include "sfd/multi_output_residual.hpp"
#include "sfd/parallel_for.hpp"
#include "sfd/pole_zero_residual.hpp"
#include "sfd/stability.hpp"
#include "sfd/zero_assignment.hpp"

namespace sfd::design {

namespace {

using sfd::detail::raise;

/// The options beyond those of every search (validate).
void validate_detection(const DetectionOptions& o) {
  if (o.free_zero_pairs < 0) raise("free_zero_pairs", "must be >= 0, got ", o.free_zero_pairs);
  if (o.softness.empty() || o.refine_softness.empty()) raise("softness", "needs at least one stage");
  for (const auto* list : {&o.softness, &o.refine_softness})
    for (double s : *list)
      if (!(s > 0) || !std::isfinite(s)) raise("softness", "every stage must be finite and > 0, got ", s);
  for (double f : o.free_zero_starts)
    if (!(f > 0 && f < 1)) raise("free_zero_starts", "must lie in (0, 1) (fractions of pi/T), got ", f);
  if (!(o.zero_radius_min > 0 && o.zero_radius_min <= 1))
    raise("zero_radius_min", "must lie in (0, 1], got ", o.zero_radius_min);
  if (!(o.zero_detune >= 0 && o.zero_detune < 1)) raise("zero_detune", "must lie in [0, 1), got ", o.zero_detune);
  if (!(o.missed_weight >= 0 && o.false_weight >= 0 && o.missed_weight + o.false_weight > 0))
    raise("weights", "must be >= 0 and not both 0, got ", o.missed_weight, " and ", o.false_weight);
}

/// A zero block of K1 and, when `searched`, the bounds of its radius (and of
/// its frequency, for a pair) as search variables.
struct Notch {
  ZeroBlock block;
  bool searched = false;
  double r_lo = 1, r_hi = 1, w_lo = 0, w_hi = 0;
};

MatrixXd notch_K1(const std::vector<Notch>& notches, double T) {
  std::vector<ZeroBlock> blocks;
  for (const auto& z : notches) blocks.push_back(z.block);
  return zero_blocks_K1(blocks, T);
}

/// A point of the search: pole slots for the n + m states (one output) or the
/// gains K2, K3, K4 (several outputs), then per searched notch its radius (and
/// frequency, for a pair).
struct Point {
  std::vector<double> x;
  std::vector<Notch> notches;
  MatrixXd K3;
  double hard = std::numeric_limits<double>::infinity();
  int evaluations = 0;
  DesignStatus status = DesignStatus::Failed;
  std::string message;
  bool ok = false;
};

/// The search of docs/method.md §6 in its steps: several starts with the
/// assigned notches, then free zero pairs added one at a time while they help.
/// One output: in the pole space, scored by the pole-zero filter. Several
/// outputs (§6.1): in the gain space, on ‖r(k)‖, by nonsmooth BFGS on the
/// exact gradient, with ρ(Ã) ≤ ρmax a wall no step crosses; the notches'
/// radius and frequency are mapped from the real line into their bounds.
class DetectionSearch {
 public:
  DetectionSearch(const DynamicModel& model, double T, const DetectionObjective& objective, DetectionOptions o)
      : model_(model), T_(T), nyquist_(pi / T), objective_(objective), o_(std::move(o)),
        threads_(thread_count(o_.threads)), gain_space_(model.C.rows() > 1) {
    progress_ = {0, 0, int(o_.start_gains.size()) + o_.starts, 0, std::numeric_limits<double>::infinity(), 0};
  }

  /// Phase 0: the assigned notches, from o.start_gains and o.starts seeded
  /// starts; the best, or none.
  std::optional<Point> best_start(const MatrixXd& K1_assigned, int& evaluations, int& best_index) {
    std::vector<Notch> assigned;
    for (const auto& b : zero_blocks(o_.frequencies, T_, notch_copies(o_.notches, model_.C.rows()))) {
      Notch z;
      z.block = b;
      z.searched = o_.free_zeros;
      z.r_lo = o_.zero_radius_min;
      z.r_hi = 1;
      z.w_lo = b.omega * (1 - o_.zero_detune);
      z.w_hi = std::min(b.omega * (1 + o_.zero_detune), nyquist_);
      assigned.push_back(z);
    }
    const MatrixXd K3 = choose_K3(model_, K1_assigned, o_.seed);  // raises for an unobservable (Al, C)
    const Eigen::VectorXcd plant_poles = Poles(model_.Al).values, zeros = Poles(K1_assigned).values;
    const std::size_t given = o_.start_gains.size();
    std::vector<Point> starts(given + std::size_t(o_.starts));
    parallel_for(starts.size(), threads_, [&](std::size_t s) {
      if (stopped()) return;
      Point& p = starts[s];
      p.notches = assigned;
      p.K3 = K3;
      const int seeded = int(s) - int(given);
      if (gain_space_) {
        DynamicGains g;
        if (seeded < 0) {
          g = o_.start_gains[s];
        }
        for (auto& z : p.notches)  // the bounded map cannot reach r = 1: start just inside
          z.block.radius = std::min(z.block.radius, z.r_hi - start_notch_pull * (z.r_hi - z.r_lo));
        if (seeded >= 0) {
          // Placed for the notches where the search starts them: placed for K1 on
          // the circle and then moved, Ã's poles would move too, past ρmax.
          const auto poles = detail::poles_from_parameters(
              detail::start_parameters(plant_poles, zeros, o_.rho_max, seeded, o_.seed), states_of(assigned), o_.rho_max);
          const auto r =
              detail::realise_for_outputs(model_, notch_K1(p.notches, T_), K3, poles, o_.rho_max, seeded, o_.seed);
          if (r.placement.status != PlacementStatus::Placed) {
            p.message = "start " + std::to_string(s + 1) +
                        ": no stabilising start: pole placement for one combination of the outputs: " +
                        r.placement.message;
            return;
          }
          g = r.gains;
        }
        p.x = gain_variables(g, p.notches);
      } else {
        p.x = seeded < 0 ? detail::parameters_from_poles(
                               Poles(residual_kernel(model_.Al, model_.C, o_.start_gains[s]).Phi).values, o_.rho_max)
                         : detail::start_parameters(plant_poles, zeros, o_.rho_max, seeded, o_.seed);
        for (const auto& z : assigned)
          if (z.searched) {
            p.x.push_back(1.0);
            if (!z.block.real) p.x.push_back(z.block.omega);
          }
      }
      search(p, o_.softness, 1.0);
    });
    best_index = -1;
    for (std::size_t s = 0; s < starts.size(); ++s) {
      evaluations += starts[s].evaluations;
      if (starts[s].ok && (best_index < 0 || starts[s].hard < starts[std::size_t(best_index)].hard)) best_index = int(s);
    }
    if (best_index < 0) {
      for (const auto& p : starts)
        if (!p.message.empty()) {
          failure_ = p.message;  // one start's reason says what went wrong
          break;
        }
      return std::nullopt;
    }
    return starts[std::size_t(best_index)];
  }

  /// Phase `pair`: a free zero pair added to `best`, starting as a cancelling
  /// pole–zero pair at each of o.free_zero_starts; the best try if it improves.
  std::optional<Point> with_free_pair(const Point& best, int pair, int& evaluations) {
    const auto g = gains_of(best.x, best.notches, best.K3);
    const Eigen::VectorXcd poles = Poles(output_kernel(model_.Al, model_.C, *g).Phi).values;
    const auto current = apply(best.x, best.notches);
    std::vector<Point> tried(o_.free_zero_starts.size());
    {
      std::lock_guard<std::mutex> lock(report_mutex_);
      progress_.phase = pair;
      progress_.starts_done = 0;
      progress_.starts = int(tried.size());
    }
    parallel_for(tried.size(), threads_, [&](std::size_t c) {
      if (stopped()) return;
      Point& p = tried[c];
      Notch z;
      z.block = {o_.free_zero_starts[c] * nyquist_, 0.9, false};
      z.searched = true;
      z.r_lo = 0.2;
      z.r_hi = 0.999;
      z.w_lo = 0.01 * nyquist_;
      z.w_hi = 0.99 * nyquist_;
      p.notches = current;
      p.notches.push_back(z);
      if (gain_space_) {
        // The new block's states start almost cut off (small seeded K2 rows and K3
        // columns): exactly zero would be a stationary point of the objective.
        UniformNoise rng(o_.seed * 7919u + std::uint64_t(pair) * 31u + c);
        DynamicGains h = *g;
        const Eigen::Index n = model_.Al.rows(), m = g->K1.rows(), outputs = model_.C.rows();
        h.K2.conservativeResize(m + 2, outputs);
        h.K3.conservativeResize(n, m + 2);
        for (Eigen::Index i = 0; i < outputs; ++i)
          for (Eigen::Index r = m; r < m + 2; ++r) h.K2(r, i) = free_pair_coupling * (rng.unit() - 0.5);
        for (Eigen::Index r = 0; r < n; ++r)
          for (Eigen::Index i = m; i < m + 2; ++i) h.K3(r, i) = free_pair_coupling * (rng.unit() - 0.5);
        p.x = gain_variables(h, p.notches);
        search(p, o_.refine_softness, 0.4);
        return;
      }
      p.K3 = choose_K3(model_, notch_K1(p.notches, T_), o_.seed + std::uint64_t(pair));
      Eigen::VectorXcd extended(poles.size() + 2);
      // COBYLA starts from the exact cancellation; a gradient there is slow to
      // part the pair, so the gradient search starts with the pole a little inside.
      const double pole_radius = z.block.radius * (gradient_search() ? free_pair_pole_pull : 1.0);
      extended << poles, std::polar(pole_radius, z.block.omega * T_), std::polar(pole_radius, -z.block.omega * T_);
      p.x = detail::parameters_from_poles(extended, o_.rho_max);
      for (const auto& b : p.notches)
        if (b.searched) {
          p.x.push_back(b.block.radius);
          if (!b.block.real) p.x.push_back(b.block.omega);
        }
      search(p, o_.refine_softness, 0.4);
    });
    int chosen = -1;
    for (std::size_t c = 0; c < tried.size(); ++c) {
      evaluations += tried[c].evaluations;
      if (tried[c].ok && tried[c].hard < best.hard && (chosen < 0 || tried[c].hard < tried[std::size_t(chosen)].hard))
        chosen = int(c);
    }
    if (chosen < 0) return std::nullopt;
    return tried[std::size_t(chosen)];
  }

  /// The gains of a point, or none where pole placement cannot realise it.
  std::optional<DynamicGains> gains_of(const std::vector<double>& x, const std::vector<Notch>& z,
                                       const MatrixXd& K3) const {
    if (gain_space_) return unpack(x, z);
    const Eigen::Index count = states_of(z);
    const std::vector<double> px(x.begin(), x.begin() + std::ptrdiff_t(count));
    const auto r = detail::realise(model_, notch_K1(apply(x, z), T_), K3,
                                   detail::poles_from_parameters(px, count, o_.rho_max), o_.rho_max);
    if (r.placement.status != PlacementStatus::Placed) return std::nullopt;
    return r.gains;
  }

  /// The factors of a point's residual filter: one zero factor per notch (in
  /// order), one pole factor per slot of poles_from_parameters (in order).
  struct Factors {
    std::vector<Section> zeros, poles;
  };

  Factors factors_of(const std::vector<double>& x, const std::vector<Notch>& z) const {
    Factors f;
    for (const auto& b : apply(x, z)) {
      const ZeroBlock& k = b.block;
      if (k.real) {
        f.zeros.push_back({k.omega == 0.0 ? -k.radius : k.radius, 0});  // 1 − λ q⁻¹, λ = ±ρ
      } else {
        f.zeros.push_back({-2 * k.radius * std::cos(k.omega * T_), k.radius * k.radius});
      }
    }
    f.poles = detail::sections_from_parameters(x, states_of(z), o_.rho_max);
    return f;
  }

  /// The residual filter of a point: its poles over K1's zeros.
  PoleZeroFilter filter_of(const std::vector<double>& x, const std::vector<Notch>& z) const {
    const Factors f = factors_of(x, z);
    return PoleZeroFilter::pair(f.zeros, f.poles);
  }

  /// ∂objective/∂x from its derivatives by the factors' coefficients (the chain rule through factors_of).
  void chain(const std::vector<double>& x, const std::vector<Notch>& z, const std::vector<std::array<double, 2>>& gz,
             const std::vector<std::array<double, 2>>& gp, std::vector<double>& grad) const {
    grad.assign(x.size(), 0.0);
    const Eigen::Index count = states_of(z);
    detail::chain_through_sections(x, count, o_.rho_max, gp, grad);
    std::size_t i = std::size_t(count);
    const auto notches = apply(x, z);
    for (std::size_t j = 0; j < notches.size(); ++j) {
      if (!notches[j].searched) continue;
      const ZeroBlock& k = notches[j].block;
      if (k.real) {
        grad[i++] = (k.omega == 0.0 ? -1.0 : 1.0) * gz[j][0];
      } else {
        const double wT = k.omega * T_;
        grad[i++] = -2 * std::cos(wT) * gz[j][0] + 2 * k.radius * gz[j][1];
        grad[i++] = 2 * k.radius * T_ * std::sin(wT) * gz[j][0];
      }
    }
  }

  /// The notches with the searched radii and frequencies of x.
  std::vector<Notch> apply(const std::vector<double>& x, std::vector<Notch> z) const {
    std::size_t at = std::size_t(notch_offset(z));
    for (auto& b : z)
      if (b.searched) {
        b.block.radius = notch_value(x[at++], b.r_lo, b.r_hi);
        if (!b.block.real) b.block.omega = notch_value(x[at++], b.w_lo, b.w_hi);
      }
    return z;
  }

  /// Gain space: x = [K2, K3, K4 (each column-major), the notches' variables].
  std::vector<double> gain_variables(const DynamicGains& g, const std::vector<Notch>& z) const {
    std::vector<double> x(std::size_t(notch_offset(z)));
    detail::put_gains(g.K2, g.K3, g.K4, x.data());
    for (const auto& b : z)
      if (b.searched) {
        x.push_back(notch_variable(b.block.radius, b.r_lo, b.r_hi));
        if (!b.block.real) x.push_back(notch_variable(b.block.omega, b.w_lo, b.w_hi));
      }
    return x;
  }

  DynamicGains unpack(const std::vector<double>& x, const std::vector<Notch>& z) const {
    return detail::gains_at(x.data(), notch_K1(apply(x, z), T_), model_.Al.rows(), model_.C.rows());
  }

  /// ∂objective/∂x in the gain space from its derivatives by the gains (the
  /// chain rule through unpack: K1's blocks ρ·R(ωT) or ±ρ, and the bounded maps).
  void gain_chain(const std::vector<double>& x, const std::vector<Notch>& z, const DynamicGains& d,
                  std::vector<double>& grad) const {
    grad.assign(x.size(), 0.0);
    detail::put_gains(d.K2, d.K3, d.K4, grad.data());
    std::size_t i = std::size_t(notch_offset(z));
    Eigen::Index at = 0;
    for (const auto& b : apply(x, z)) {
      const ZeroBlock& k = b.block;
      if (k.real) {
        if (b.searched) {
          grad[i] = (k.omega == 0.0 ? 1.0 : -1.0) * d.K1(at, at) * notch_slope(x[i], b.r_lo, b.r_hi);
          ++i;
        }
        at += 1;
        continue;
      }
      if (b.searched) {
        const double c = std::cos(k.omega * T_), s = std::sin(k.omega * T_);
        const Eigen::Matrix2d D = d.K1.block<2, 2>(at, at);
        const double by_radius = D(0, 0) * c - D(0, 1) * s + D(1, 0) * s + D(1, 1) * c;
        const double by_omega = k.radius * T_ * (-D(0, 0) * s - D(0, 1) * c + D(1, 0) * c - D(1, 1) * s);
        grad[i] = by_radius * notch_slope(x[i], b.r_lo, b.r_hi);
        grad[i + 1] = by_omega * notch_slope(x[i + 1], b.w_lo, b.w_hi);
        i += 2;
      }
      at += 2;
    }
  }

  bool stopped() const { return o_.stop && o_.stop->load(); }

  /// Why no start succeeded (after best_start found none), if a start said.
  const std::string& failure() const { return failure_; }

 private:
  Eigen::Index states_of(const std::vector<Notch>& z) const {
    Eigen::Index m = 0;
    for (const auto& b : z) m += b.block.real ? 1 : 2;
    return model_.Al.rows() + m;
  }

  /// Where the notches' variables start in x.
  Eigen::Index notch_offset(const std::vector<Notch>& z) const {
    if (!gain_space_) return states_of(z);
    const Eigen::Index n = model_.Al.rows();
    return detail::gain_variable_count(n, states_of(z) - n, model_.C.rows());
  }

  /// A notch variable's value: itself (pole space, under COBYLA's bounds) or
  /// lo + (hi − lo) σ(v) (gain space, where the search has no bounds), its
  /// derivative, and its inverse.
  double notch_value(double v, double lo, double hi) const {
    return gain_space_ ? lo + (hi - lo) / (1 + std::exp(-v)) : v;
  }
  double notch_slope(double v, double lo, double hi) const {
    const double s = 1 / (1 + std::exp(-v));
    return (hi - lo) * s * (1 - s);
  }
  double notch_variable(double value, double lo, double hi) const {
    if (!gain_space_) return value;
    const double f = std::min(1 - 1e-9, std::max(1e-9, (value - lo) / (hi - lo)));
    return std::log(f / (1 - f));
  }

  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }

  void report(bool task_done, double hard) {
    std::lock_guard<std::mutex> lock(report_mutex_);
    if (task_done) {
      ++progress_.starts_done;
      progress_.best = std::min(progress_.best, hard);
    } else {
      ++progress_.evaluations;
    }
    progress_.seconds = seconds();
    if (o_.progress) o_.progress(progress_);
  }

  /// Annealed COBYLA stages from p.x; `step` scales the initial steps.
  void search(Point& p, const std::vector<double>& softness, double step) {
    SearchProblem prob;
    prob.max_evaluations = o_.max_evaluations;
    prob.xtol_rel = 1e-6;
    prob.stop = o_.stop;
    prob.on_evaluation = [&](int, double) { report(false, 0); };
    if (gain_space_) return search_gains(p, softness, prob);  // no bounds: the variables are unbounded
    detail::add_pole_slots(prob, states_of(p.notches), o_.rho_max, 0.05 * step, 0.1 * step);
    for (const auto& b : p.notches)
      if (b.searched) {
        prob.lower.push_back(b.r_lo);
        prob.upper.push_back(b.r_hi);
        prob.initial_step.push_back(std::max(1e-3, 0.25 * (b.r_hi - b.r_lo)) * step);
        if (!b.block.real) {
          prob.lower.push_back(b.w_lo);
          prob.upper.push_back(b.w_hi);
          prob.initial_step.push_back(std::max(1e-3 * nyquist_, 0.25 * (b.w_hi - b.w_lo)) * step);
        }
      }
    // Bounds hold the start: clip (a pole radius at ρmax, a detuned ω).
    for (std::size_t i = 0; i < p.x.size(); ++i) p.x[i] = std::min(prob.upper[i], std::max(prob.lower[i], p.x[i]));
    if (gradient_search()) return search_with_gradient(p, softness, prob);
    for (double soft : softness) {
      prob.x0 = p.x;
      // Scored from the poles and notches alone (pole_zero_residual.hpp): no gains until the stage's end.
      prob.evaluate = [&, soft](const std::vector<double>& v, double&) {
        return objective_.evaluate(filter_of(v, p.notches), soft);
      };
      const Outcome stage = minimise_cobyla(prob);
      p.evaluations += stage.evaluations;
      p.status = stage.status;
      p.message = stage.message;
      if (std::isfinite(stage.f) && gains_of(stage.x, p.notches, p.K3)) p.x = stage.x;  // else keep a realisable point
      for (double& st : prob.initial_step) st *= 0.5;
      if (stopped()) break;
    }
    finish(p);
  }

  /// The stages by L-BFGS on the exact gradient (detection_objective.hpp):
  /// each holds the records' noise distributions at its start and is run
  /// again from its end while that lowers the objective by more than 1e-4
  /// points, up to 4 times, so that the distributions follow the point. Records
  /// that all carry output noise score the same at every softness: one stage.
  void search_with_gradient(Point& p, const std::vector<double>& softness, SearchProblem& prob) {
    const std::vector<double> stages = objective_.all_noisy() ? std::vector<double>{softness.back()} : softness;
    std::vector<std::array<double, 2>> gz, gp;
    for (double soft : stages) {
      double last = std::numeric_limits<double>::infinity();
      for (int hold = 0; hold < 4 && !stopped(); ++hold) {
        const auto noise = objective_.noise_at(filter_of(p.x, p.notches));
        prob.x0 = p.x;
        prob.evaluate_with_gradient = [&, soft](const std::vector<double>& v, std::vector<double>& grad) {
          const double f = objective_.evaluate(filter_of(v, p.notches), soft, noise, gz, gp);
          chain(v, p.notches, gz, gp, grad);
          return f;
        };
        const Outcome stage = minimise_lbfgs(prob);
        p.evaluations += stage.evaluations;
        p.status = stage.status;
        p.message = stage.message;
        if (std::isfinite(stage.f) && gains_of(stage.x, p.notches, p.K3)) p.x = stage.x;
        const double now = objective_.evaluate(filter_of(p.x, p.notches), soft);
        if (!(now < last - 1e-4)) break;
        last = now;
      }
      if (stopped()) break;
    }
    polish(p, stages.back(), prob);
    finish(p);
  }

  /// Several outputs: the stages by nonsmooth BFGS on the exact gradient on
  /// ‖r(k)‖ (detection_objective.hpp), over the gains and the notches' variables.
  void search_gains(Point& p, const std::vector<double>& softness, SearchProblem& prob) {
    KernelGradient by_kernel;
    for (double soft : softness) {
      prob.x0 = p.x;
      prob.evaluate_with_gradient = [&, soft](const std::vector<double>& v, std::vector<double>& grad) {
        const OutputKernel k = output_kernel(model_.Al, model_.C, unpack(v, p.notches));
        if (!(Poles(k.Phi).spectral_radius <= o_.rho_max)) return std::numeric_limits<double>::infinity();
        const double f = objective_.evaluate(k, soft, by_kernel);
        gain_chain(v, p.notches, gains_gradient(by_kernel, model_.C, model_.Al.rows()), grad);
        return f;
      };
      const Outcome stage = minimise_nonsmooth_bfgs(prob);
      p.evaluations += stage.evaluations;
      p.status = stage.status;
      p.message = stage.message;
      if (stage.status == DesignStatus::Infeasible) {  // name the constraint and a remedy
        const double rho = Poles(output_kernel(model_.Al, model_.C, unpack(prob.x0, p.notches)).Phi).spectral_radius;
        p.message = sfd::detail::text("the start's residual poles have radius ", rho, " > rho_max = ", o_.rho_max,
                                      "; give a larger --rho-max or fewer --frequencies");
      }
      if (stage.feasible) p.x = stage.x;
      if (stopped()) break;
    }
    finish(p);
  }

  /// A short COBYLA run from the gradient search's end on the objective itself
  /// (noise distributions live), for what the held distributions hide from the gradient.
  void polish(Point& p, double soft, SearchProblem& prob) {
    if (stopped()) return;
    prob.x0 = p.x;
    SearchProblem polish = prob;
    polish.max_evaluations = std::min(prob.max_evaluations, polish_evaluations);
    for (double& st : polish.initial_step) st *= 0.25;
    polish.evaluate = [&, soft](const std::vector<double>& v, double&) {
      return objective_.evaluate(filter_of(v, p.notches), soft);
    };
    const Outcome stage = minimise_cobyla(polish);
    p.evaluations += stage.evaluations;
    if (std::isfinite(stage.f) && gains_of(stage.x, p.notches, p.K3)) p.x = stage.x;
  }

  static constexpr int polish_evaluations = 600;
  static constexpr double free_pair_pole_pull = 0.9;
  static constexpr double free_pair_coupling = 0.05;  // gain space: a new block's K2 rows and K3 columns, ±half
  static constexpr double start_notch_pull = 0.02;    // gain space: an assigned notch starts this fraction inside

  bool gradient_search() const { return o_.search == DetectionSearchMethod::Gradient && objective_.has_gradient(); }

  /// A searched point's hard objective, by its gains (a gain-space point only inside ρmax).
  void finish(Point& p) {
    const auto g = gains_of(p.x, p.notches, p.K3);
    if (!g) return;
    if (gain_space_ && !(Poles(output_kernel(model_.Al, model_.C, *g).Phi).spectral_radius <= o_.rho_max)) return;
    p.hard = objective_(*g, 0);
    p.ok = true;
    report(true, p.hard);
  }

  const DynamicModel& model_;
  const double T_, nyquist_;
  const DetectionObjective& objective_;
  const DetectionOptions o_;
  const unsigned threads_;
  const bool gain_space_;
  const std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
  std::mutex report_mutex_;
  DetectionProgress progress_;
  std::string failure_;
};

}  // namespace

DetectionResult design_for_detection(const DynamicModel& model, double sample_time,
                                     const std::vector<DetectionRecord>& training, DetectionOptions o) {
  const double T = sample_time;
  const auto t0 = std::chrono::steady_clock::now();
  auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  const FrequencyBand dband = validate(o, T);
  validate_detection(o);
  if (model.C.rows() > 1 && o.search == DetectionSearchMethod::Cobyla)
    raise("search", "COBYLA searches one output's poles; several outputs are searched in the gain space by gradient");
  const int copies = notch_copies(o.notches, model.C.rows());
  if (!o.frequencies.empty()) detail::check_notch_copies(model, copies);
  const MatrixXd K1_assigned = zero_assignment_K1(o.frequencies, T, copies);  // validates the frequencies
  for (std::size_t i = 0; i < o.start_gains.size(); ++i) {
    const std::string where = "start_gains[" + std::to_string(i) + "]";
    if (const Problem e = o.start_gains[i].check(model.Al.rows(), model.C.rows())) raise(where + "." + field_name(e), describe(e));
    if (o.start_gains[i].K1 != K1_assigned) raise(where + ".K1", "must be the assigned frequencies' K1");
    if (!(Poles(error_dynamics(model, o.start_gains[i]).A).spectral_radius <= o.rho_max))
      raise(where, "rho(A~) exceeds rho_max = ", o.rho_max);
  }
  const DetectionObjective objective(model, training, o.missed_weight, o.false_weight);

  DetectionSearch search(model, T, objective, o);
  DetectionResult res;
  res.missed_weight = o.missed_weight;
  res.false_weight = o.false_weight;
  int best_index = -1;
  auto best = search.best_start(K1_assigned, res.evaluations, best_index);
  if (!best) {
    res.status = search.stopped() ? DesignStatus::ForcedStop : DesignStatus::Failed;
    res.message = search.failure().empty() ? "no start reached a design that pole placement could realise"
                                           : "no start reached a design; " + search.failure();
    res.seconds = seconds();
    return res;
  }
  res.best_start = best_index + 1;
  for (int pair = 1; pair <= o.free_zero_pairs && !search.stopped(); ++pair) {
    auto improved = search.with_free_pair(*best, pair, res.evaluations);
    if (!improved) break;  // no start improved: more zeros will not help either
    best = std::move(improved);
    res.free_pairs_added = pair;
  }

  res.seconds = seconds();
  res.status = search.stopped() ? DesignStatus::ForcedStop : best->status;
  res.message = search.stopped() ? "stopped; the best design found so far is kept" : best->message;
  res.gains = *search.gains_of(best->x, best->notches, best->K3);
  for (const auto& b : search.apply(best->x, best->notches)) {
    res.notch_frequencies.push_back(b.block.omega);
    res.notch_radii.push_back(b.block.radius);
  }
  // A given start as it is, where no search improved on it (in the gain space
  // its notches start just inside the unit circle, so its search starts beside it).
  for (std::size_t i = 0; i < o.start_gains.size(); ++i)
    if (const double as_given = objective(o.start_gains[i], 0); as_given < best->hard) {
      best->hard = as_given;
      res.gains = o.start_gains[i];
      res.best_start = int(i) + 1;
      res.free_pairs_added = 0;
      res.notch_frequencies.clear();
      res.notch_radii.clear();
      for (const auto& b : zero_blocks(o.frequencies, T, copies)) {
        res.notch_frequencies.push_back(b.omega);
        res.notch_radii.push_back(b.radius);
      }
      res.message = "no search improved on start_gains[" + std::to_string(i) + "], which is kept";
    }
  res.objective = objective(res.gains, 0, &res.training);
  certify(res, model, dband, o.fault_band, T, o.rho_max, design_limit(model, o.fault_band, T));
  return res;
}

}  // namespace sfd::design
