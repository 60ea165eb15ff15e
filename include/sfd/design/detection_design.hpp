#pragma once
/// \file design/detection_design.hpp
/// Detection-oriented design (docs/method.md §6): choose the observer for
/// few missed and few false alarms at the user's threshold — a fixed r_t, or
/// the r_t that gives a target false-alarm rate — measured on recorded or
/// simulated training data, instead of for J = H∞,F / H−,F.
///
/// Search space (one output): the n + m closed-loop poles, as in the pole-space
/// J design, plus optionally the notches of K1 — each assigned frequency's
/// rotation block becomes ρ·R(ω'T) with ρ ∈ [ρmin, 1] and ω' within ±detune of
/// ω, so the zeros may leave the unit circle a little to trade notch depth for
/// a better fault response. The objective is a smooth surrogate of the alarm
/// rates: an alarm counts σ((|r| − r_t)/(s·r_t)) (a logistic step of relative
/// width s), annealed over stages s = 0.15, 0.08, 0.04, each a COBYLA run from
/// the last. A record that says how much uniform output noise it leaves out
/// (`output_noise`) is instead scored by the rates' expectation over that noise
/// (box_sum_distribution.hpp), which is smooth by itself and stands for
/// infinitely many noise seeds. Starts run on all cores; each start is
/// independent, so the result does not depend on the number of threads.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <functional>
#include <limits>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <tuple>
#include <utility>
#include <vector>

#include "../batch_residual.hpp"
#include "../box_sum_distribution.hpp"
#include "../detection_objective.hpp"
#include "../error_dynamics.hpp"
#include "../indices.hpp"
#include "../observer_synthesis.hpp"
#include "../evaluation.hpp"
#include "../stability.hpp"
#include "../threshold.hpp"
#include "../zero_assignment.hpp"
#include "nlopt_driver.hpp"
#include "observer_design.hpp"

namespace sfd::design {

struct DetectionProgress {
  int phase = 0;                 ///< 0: the starts; j: adding free zero pair j
  int starts_done = 0, starts = 0;  ///< tasks of this phase done, and how many
  int evaluations = 0;       ///< all starts so far
  double best = 0;           ///< best smoothed objective so far [percentage points]
  double seconds = 0;
};

struct DetectionOptions {
  std::vector<double> frequencies;            ///< ω of K1's notches [rad/s]
  bool free_zeros = true;                     ///< let the notches move (radius, detune)
  double zero_radius_min = 0.9;
  double zero_detune = 0.15;                  ///< relative
  int free_zero_pairs = 2;                    ///< extra zero pairs (2 states each), added one by one
  std::vector<double> free_zero_starts{0.04, 0.13, 0.3};  ///< where a new pair starts, as fractions of π/T
  double missed_weight = 1, false_weight = 1;
  std::vector<double> softness{0.3, 0.15, 0.08, 0.04};
  std::vector<double> refine_softness{0.08, 0.04, 0.02};  ///< stages after adding a free pair
  double rho_max = 0.999;
  int starts = 8;
  std::uint64_t seed = 1;
  int max_evaluations = 3000;                 ///< per start and stage
  unsigned threads = 0;                       ///< 0: all cores
  FrequencyBand fault_band{0, 1};             ///< for the J / J* report
  std::optional<FrequencyBand> disturbance_band;  ///< Ωd; none: [0, π/T]
  const std::atomic<bool>* stop = nullptr;
  std::function<void(const DetectionProgress&)> progress;  ///< called from one thread at a time
};

struct DetectionResult {
  DesignStatus status = DesignStatus::Failed;
  std::string message;
  DynamicGains gains;
  std::vector<double> notch_frequencies;  ///< ω of K1's blocks [rad/s]: the assigned ones, then free pairs
  std::vector<double> notch_radii;        ///< ρ of K1's blocks
  int free_pairs_added = 0;               ///< free zero pairs that improved the objective
  double objective = 0;                   ///< weighted hard rates on the training records [percentage points]
  std::vector<RecordRates> training;      ///< per record: hard (or expected) rates, and the r_t they used
  PerformanceIndex index;                 ///< J of the result (reported, not optimised), certified
  BandExtremum limit;                     ///< J*, certified
  std::string no_bound;                   ///< why J* bounds nothing here; "" where it is a bound
  double ratio = 0;                       ///< J / J*; NaN where J* is no bound
  std::vector<std::string> warnings;      ///< what a user should know before trusting the design
  double spectral_radius = 0;
  int evaluations = 0;
  int best_start = 0;
  double seconds = 0;
};

namespace detail {

/// One zero block of K1: a pair ρ·e^{±jωT} (a scaled 2×2 rotation), or a real
/// zero ±ρ for ω = 0 or π/T. When `searched`, ρ (and ω for a pair) are search
/// variables within the bounds.
struct Notch {
  double radius = 1, omega = 0;
  bool real = false, searched = false;
  double r_lo = 1, r_hi = 1, w_lo = 0, w_hi = 0;
};

inline MatrixXd notch_K1(const std::vector<Notch>& notches, double T) {
  Eigen::Index m = 0;
  for (const auto& z : notches) m += z.real ? 1 : 2;
  MatrixXd K1 = MatrixXd::Zero(m, m);
  Eigen::Index at = 0;
  for (const auto& z : notches) {
    if (z.real) {
      K1(at, at) = z.radius * (z.omega == 0 ? 1 : -1);
      at += 1;
    } else {
      const double c = z.radius * std::cos(z.omega * T), s = z.radius * std::sin(z.omega * T);
      K1.block<2, 2>(at, at) << c, -s, s, c;
      at += 2;
    }
  }
  return K1;
}

/// Runs f(0) … f(tasks − 1) on up to `threads` threads (the caller's included).
/// An exception from a task is kept and rethrown after all threads joined.
template <typename F>
void parallel_for(int tasks, unsigned threads, const F& f) {
  std::atomic<int> next{0};
  std::mutex error_mutex;
  std::exception_ptr error;
  auto worker = [&] {
    for (int t; (t = next++) < tasks;) {
      try {
        f(t);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  for (unsigned i = 1; i < std::min<unsigned>(threads, unsigned(std::max(tasks, 1))); ++i) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace detail

/// Designs gains for few missed and false alarms on `training` (one output).
/// Throws sfd::Error for bad options or records (sizes, non-finite samples,
/// thresholds ≤ 0, no faulty or no fault-free sample at all) and for an
/// unobservable (Al, C).
template <typename Dims>
DetectionResult design_for_detection(const NominalModel<double, Dims>& model, double sample_time,
                                     const std::vector<DetectionRecord>& training, DetectionOptions o) {
  const double T = sample_time, nyquist = pi / T;
  const auto t0 = std::chrono::steady_clock::now();
  auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  using sfd::detail::raise;
  if (model.C.rows() != 1) raise("C", "the detection-oriented design needs one output, the plant has ", model.C.rows());
  check_rho_max(o.rho_max);
  if (o.starts < 1) raise("starts", "must be >= 1, got ", o.starts);
  if (o.max_evaluations < 1) raise("max_evaluations", "must be >= 1, got ", o.max_evaluations);
  if (o.frequencies.empty()) raise("frequencies", "no frequency to assign (give at least one)");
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
  if (training.empty()) raise("training", "no training record");
  const FrequencyBand dband = o.disturbance_band.value_or(FrequencyBand::full(T));
  dband.validate(T, "disturbance_band");
  o.fault_band.validate(T, "fault_band");
  const MatrixXd K1_assigned = zero_assignment_K1(o.frequencies, T);  // validates the frequencies

  const Eigen::Index n = model.Al.rows();
  std::vector<sfd::detail::PreparedRecord> prepared;
  double total_faulty = 0, total_free = 0;
  for (std::size_t i = 0; i < training.size(); ++i) {
    sfd::detail::check_record(training[i], model.B.cols(), "training[" + std::to_string(i) + "]");
    auto p = sfd::detail::prepare_record(model, training[i]);
    total_faulty += p.faulty;
    total_free += p.fault_free;
    prepared.push_back(std::move(p));
  }
  if (total_faulty == 0 || total_free == 0)
    raise("training", "needs faulty and fault-free samples (has ", total_faulty, " and ", total_free, ")");

  // A point of the search: pole slots for the n + m states, then per searched
  // notch its radius (and frequency, for a pair).
  struct Point {
    std::vector<double> x;
    std::vector<detail::Notch> notches;
    MatrixXd K3;
    double hard = std::numeric_limits<double>::infinity();
    int evaluations = 0;
    DesignStatus status = DesignStatus::Failed;
    std::string message;
    bool ok = false;
  };
  auto states_of = [&](const std::vector<detail::Notch>& z) {
    Eigen::Index m = 0;
    for (const auto& b : z) m += b.real ? 1 : 2;
    return n + m;
  };
  auto apply = [&](const std::vector<double>& x, std::vector<detail::Notch> z) {
    std::size_t at = std::size_t(states_of(z));
    for (auto& b : z)
      if (b.searched) {
        b.radius = x[at++];
        if (!b.real) b.omega = x[at++];
      }
    return z;
  };
  auto gains_of = [&](const std::vector<double>& x, const std::vector<detail::Notch>& z,
                      const MatrixXd& K3) -> std::optional<DynamicGains> {
    const Eigen::Index count = states_of(z);
    const std::vector<double> px(x.begin(), x.begin() + std::ptrdiff_t(count));
    const auto r = design::detail::realise(model, detail::notch_K1(apply(x, z), T), K3,
                                           design::detail::poles_from_parameters(px, count, o.rho_max));
    if (r.placement.status != PlacementStatus::Placed) return std::nullopt;
    return r.gains;
  };
  // Percentage points: weighted mean over the records of missed + false.
  auto objective = [&](const DynamicGains& g, double soft, std::vector<RecordRates>* per_record) {
    const auto kernel = residual_kernel(model.Al, model.C, g);
    thread_local sfd::detail::RecordScratch scratch;  // one per thread
    scratch.noise_of = nullptr;                  // new gains, new noise distribution
    double total = 0;
    for (const auto& p : prepared) {
      const RecordRates r = sfd::detail::score_record(kernel, p, soft, scratch);
      if (per_record) per_record->push_back(r);
      total += o.missed_weight * r.missed + o.false_weight * r.false_alarms;
    }
    return 100 * total / double(prepared.size());
  };

  std::mutex report_mutex;
  DetectionProgress progress{0, 0, o.starts, 0, std::numeric_limits<double>::infinity(), 0};
  auto report = [&](bool task_done, double hard) {
    std::lock_guard<std::mutex> lock(report_mutex);
    if (task_done) {
      ++progress.starts_done;
      progress.best = std::min(progress.best, hard);
    } else {
      ++progress.evaluations;
    }
    progress.seconds = seconds();
    if (o.progress) o.progress(progress);
  };
  auto is_stopped = [&] { return o.stop && o.stop->load(); };

  // Annealed COBYLA stages from p.x; `step` scales the initial steps.
  auto search = [&](Point& p, const std::vector<double>& softness, double step) {
    const Eigen::Index count = states_of(p.notches);
    SearchProblem prob;
    for (Eigen::Index k = 0; k + 1 < count; k += 2) {
      prob.lower.insert(prob.lower.end(), {-o.rho_max, -1.0});
      prob.upper.insert(prob.upper.end(), {o.rho_max, 1.0});
      prob.initial_step.insert(prob.initial_step.end(), {0.05 * step, 0.1 * step});
    }
    if (count % 2) {
      prob.lower.push_back(-o.rho_max);
      prob.upper.push_back(o.rho_max);
      prob.initial_step.push_back(0.05 * step);
    }
    for (const auto& b : p.notches)
      if (b.searched) {
        prob.lower.push_back(b.r_lo);
        prob.upper.push_back(b.r_hi);
        prob.initial_step.push_back(std::max(1e-3, 0.25 * (b.r_hi - b.r_lo)) * step);
        if (!b.real) {
          prob.lower.push_back(b.w_lo);
          prob.upper.push_back(b.w_hi);
          prob.initial_step.push_back(std::max(1e-3 * nyquist, 0.25 * (b.w_hi - b.w_lo)) * step);
        }
      }
    // Bounds hold the start: clip (a pole radius at ρmax, a detuned ω).
    for (std::size_t i = 0; i < p.x.size(); ++i) p.x[i] = std::min(prob.upper[i], std::max(prob.lower[i], p.x[i]));
    prob.max_evaluations = o.max_evaluations;
    prob.xtol_rel = 1e-6;
    prob.stop = o.stop;
    prob.on_evaluation = [&](int, double) { report(false, 0); };
    for (double soft : softness) {
      prob.x0 = p.x;
      prob.evaluate = [&, soft](const std::vector<double>& v, double&) {
        const auto g = gains_of(v, p.notches, p.K3);
        return g ? objective(*g, soft, nullptr) : 1e6;
      };
      const Outcome stage = minimise_cobyla(prob);
      p.evaluations += stage.evaluations;
      p.status = stage.status;
      p.message = stage.message;
      if (stage.f < 1e6) p.x = stage.x;
      for (double& st : prob.initial_step) st *= 0.5;
      if (is_stopped()) break;
    }
    const auto g = gains_of(p.x, p.notches, p.K3);
    if (!g) return;
    p.hard = objective(*g, 0, nullptr);
    p.ok = true;
    report(true, p.hard);
  };
  const unsigned threads = o.threads ? o.threads : std::max(1u, std::thread::hardware_concurrency());

  // Phase 0: the assigned notches, several starts.
  std::vector<detail::Notch> assigned;
  for (double w : o.frequencies) {
    detail::Notch z;
    z.omega = w;
    z.real = w == 0.0 || sfd::detail::is_nyquist(w, nyquist);
    z.searched = o.free_zeros;
    z.r_lo = o.zero_radius_min;
    z.r_hi = 1;
    z.w_lo = w * (1 - o.zero_detune);
    z.w_hi = std::min(w * (1 + o.zero_detune), nyquist);
    assigned.push_back(z);
  }
  const MatrixXd K3_assigned = choose_K3(model, K1_assigned, o.seed);  // raises for an unobservable (Al, C)
  std::vector<Point> starts(std::size_t(o.starts));
  detail::parallel_for(o.starts, threads, [&](int s) {
    if (is_stopped()) return;
    Point& p = starts[std::size_t(s)];
    p.notches = assigned;
    p.K3 = K3_assigned;
    p.x = design::detail::start_parameters(Poles(model.Al).values, Poles(K1_assigned).values, o.rho_max, s, o.seed);
    for (const auto& b : assigned)
      if (b.searched) {
        p.x.push_back(1.0);
        if (!b.real) p.x.push_back(b.omega);
      }
    search(p, o.softness, 1.0);
  });
  DetectionResult res;
  int best_index = -1;
  for (int s = 0; s < o.starts; ++s) {
    res.evaluations += starts[std::size_t(s)].evaluations;
    if (starts[std::size_t(s)].ok &&
        (best_index < 0 || starts[std::size_t(s)].hard < starts[std::size_t(best_index)].hard))
      best_index = s;
  }
  if (best_index < 0) {
    res.status = is_stopped() ? DesignStatus::ForcedStop : DesignStatus::Failed;
    res.message = "no start reached a design that pole placement could realise";
    res.seconds = seconds();
    return res;
  }
  res.best_start = best_index + 1;
  Point best = starts[std::size_t(best_index)];

  // Phases 1…: add a free zero pair, starting as a cancelling pole–zero pair.
  for (int pair = 1; pair <= o.free_zero_pairs && !is_stopped(); ++pair) {
    const auto g = gains_of(best.x, best.notches, best.K3);
    const Eigen::VectorXcd poles = Poles(residual_kernel(model.Al, model.C, *g).Phi).values;
    const auto current = apply(best.x, best.notches);
    std::vector<Point> tried(o.free_zero_starts.size());
    {
      std::lock_guard<std::mutex> lock(report_mutex);
      progress.phase = pair;
      progress.starts_done = 0;
      progress.starts = int(tried.size());
    }
    detail::parallel_for(int(tried.size()), threads, [&](int c) {
      if (is_stopped()) return;
      Point& p = tried[std::size_t(c)];
      detail::Notch z;
      z.omega = o.free_zero_starts[std::size_t(c)] * nyquist;
      z.radius = 0.9;
      z.searched = true;
      z.r_lo = 0.2;
      z.r_hi = 0.999;
      z.w_lo = 0.01 * nyquist;
      z.w_hi = 0.99 * nyquist;
      p.notches = current;
      p.notches.push_back(z);
      p.K3 = choose_K3(model, detail::notch_K1(p.notches, T), o.seed + std::uint64_t(pair));
      Eigen::VectorXcd extended(poles.size() + 2);
      extended << poles, std::polar(z.radius, z.omega * T), std::polar(z.radius, -z.omega * T);
      p.x = design::detail::parameters_from_poles(extended, o.rho_max);
      for (const auto& b : p.notches)
        if (b.searched) {
          p.x.push_back(b.radius);
          if (!b.real) p.x.push_back(b.omega);
        }
      search(p, o.refine_softness, 0.4);
    });
    int chosen = -1;
    for (std::size_t c = 0; c < tried.size(); ++c) {
      res.evaluations += tried[c].evaluations;
      if (tried[c].ok && tried[c].hard < best.hard && (chosen < 0 || tried[c].hard < tried[std::size_t(chosen)].hard))
        chosen = int(c);
    }
    if (chosen < 0) break;  // no start improved: more zeros will not help either
    best = tried[std::size_t(chosen)];
    res.free_pairs_added = pair;
  }

  res.seconds = seconds();
  res.status = is_stopped() ? DesignStatus::ForcedStop : best.status;
  res.message = is_stopped() ? "stopped; the best design found so far is kept" : best.message;
  res.gains = *gains_of(best.x, best.notches, best.K3);
  for (const auto& b : apply(best.x, best.notches)) {
    res.notch_frequencies.push_back(b.omega);
    res.notch_radii.push_back(b.radius);
  }
  res.objective = objective(res.gains, 0, &res.training);
  const auto e = error_dynamics(model, res.gains);
  const Poles poles(e.A);
  res.spectral_radius = poles.spectral_radius;
  res.index = performance_index(e, dband, o.fault_band, T, poles);
  res.limit = design_limit(model, o.fault_band, T);
  res.no_bound = bound_missing(model.C.rows(), dband, o.fault_band);
  res.ratio = bound_ratio(res.index, res.limit, res.no_bound);
  res.warnings =
      design::detail::design_warnings(res.index, res.spectral_radius, o.rho_max, dband, o.fault_band);
  return res;
}

}  // namespace sfd::design
