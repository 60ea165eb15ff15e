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

#include "pole_slots.hpp"
#include "sfd/error_dynamics.hpp"
#include "sfd/indices.hpp"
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

/// A point of the search: pole slots for the n + m states, then per searched
/// notch its radius (and frequency, for a pair).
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
class DetectionSearch {
 public:
  DetectionSearch(const DynamicModel& model, double T, const DetectionObjective& objective, DetectionOptions o)
      : model_(model), T_(T), nyquist_(pi / T), objective_(objective), o_(std::move(o)),
        threads_(thread_count(o_.threads)) {
    progress_ = {0, 0, o_.starts, 0, std::numeric_limits<double>::infinity(), 0};
  }

  /// Phase 0: the assigned notches, o.starts seeded starts; the best, or none.
  std::optional<Point> best_start(const MatrixXd& K1_assigned, int& evaluations, int& best_index) {
    std::vector<Notch> assigned;
    for (const auto& b : zero_blocks(o_.frequencies, T_)) {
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
    std::vector<Point> starts(std::size_t(o_.starts));
    parallel_for(starts.size(), threads_, [&](std::size_t s) {
      if (stopped()) return;
      Point& p = starts[s];
      p.notches = assigned;
      p.K3 = K3;
      p.x = detail::start_parameters(plant_poles, zeros, o_.rho_max, int(s), o_.seed);
      for (const auto& z : assigned)
        if (z.searched) {
          p.x.push_back(1.0);
          if (!z.block.real) p.x.push_back(z.block.omega);
        }
      search(p, o_.softness, 1.0);
    });
    best_index = -1;
    for (std::size_t s = 0; s < starts.size(); ++s) {
      evaluations += starts[s].evaluations;
      if (starts[s].ok && (best_index < 0 || starts[s].hard < starts[std::size_t(best_index)].hard)) best_index = int(s);
    }
    if (best_index < 0) return std::nullopt;
    return starts[std::size_t(best_index)];
  }

  /// Phase `pair`: a free zero pair added to `best`, starting as a cancelling
  /// pole–zero pair at each of o.free_zero_starts; the best try if it improves.
  std::optional<Point> with_free_pair(const Point& best, int pair, int& evaluations) {
    const auto g = gains_of(best.x, best.notches, best.K3);
    const Eigen::VectorXcd poles = Poles(residual_kernel(model_.Al, model_.C, *g).Phi).values;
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
    const Eigen::Index count = states_of(z);
    const std::vector<double> px(x.begin(), x.begin() + std::ptrdiff_t(count));
    const auto r = detail::realise(model_, notch_K1(apply(x, z), T_), K3,
                                   detail::poles_from_parameters(px, count, o_.rho_max));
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
    std::size_t at = std::size_t(states_of(z));
    for (auto& b : z)
      if (b.searched) {
        b.block.radius = x[at++];
        if (!b.block.real) b.block.omega = x[at++];
      }
    return z;
  }

  bool stopped() const { return o_.stop && o_.stop->load(); }

 private:
  Eigen::Index states_of(const std::vector<Notch>& z) const {
    Eigen::Index m = 0;
    for (const auto& b : z) m += b.block.real ? 1 : 2;
    return model_.Al.rows() + m;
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
    prob.max_evaluations = o_.max_evaluations;
    prob.xtol_rel = 1e-6;
    prob.stop = o_.stop;
    prob.on_evaluation = [&](int, double) { report(false, 0); };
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

  bool gradient_search() const { return o_.search == DetectionSearchMethod::Gradient && objective_.has_gradient(); }

  /// A searched point's hard objective, by its gains.
  void finish(Point& p) {
    const auto g = gains_of(p.x, p.notches, p.K3);
    if (!g) return;
    p.hard = objective_(*g, 0);
    p.ok = true;
    report(true, p.hard);
  }

  const DynamicModel& model_;
  const double T_, nyquist_;
  const DetectionObjective& objective_;
  const DetectionOptions o_;
  const unsigned threads_;
  const std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
  std::mutex report_mutex_;
  DetectionProgress progress_;
};

}  // namespace

DetectionResult design_for_detection(const DynamicModel& model, double sample_time,
                                     const std::vector<DetectionRecord>& training, DetectionOptions o) {
  const double T = sample_time;
  const auto t0 = std::chrono::steady_clock::now();
  auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  if (model.C.rows() != 1) raise("C", "the detection-oriented design needs one output, the plant has ", model.C.rows());
  const FrequencyBand dband = validate(o, T);
  validate_detection(o);
  const MatrixXd K1_assigned = zero_assignment_K1(o.frequencies, T);  // validates the frequencies
  const DetectionObjective objective(model, training, o.missed_weight, o.false_weight);

  DetectionSearch search(model, T, objective, o);
  DetectionResult res;
  int best_index = -1;
  auto best = search.best_start(K1_assigned, res.evaluations, best_index);
  if (!best) {
    res.status = search.stopped() ? DesignStatus::ForcedStop : DesignStatus::Failed;
    res.message = "no start reached a design that pole placement could realise";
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
  res.objective = objective(res.gains, 0, &res.training);
  certify(res, model, dband, o.fault_band, T, o.rho_max, design_limit(model, o.fault_band, T));
  return res;
}

}  // namespace sfd::design
