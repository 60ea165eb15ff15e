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

/// One record to train (or evaluate) on: what the observer sees, and the truth.
struct DetectionRecord {
  MatrixXd u;                       ///< samples × nu
  VectorXd y;                       ///< samples (one output)
  /// Per sample: 1 where a fault is active, 0 fault-free, 2 neither (a recovery
  /// window after a fault: not counted, see sfd::sample_classes).
  std::vector<unsigned char> faulty;
  double threshold = 0;             ///< r_t: alarm when |r(k)| > r_t (unless `false_rate` is set)
  /// A target false-alarm rate in [0, 1). When set, `threshold` is not used:
  /// r_t is, for each design, where the fault-free samples of `calibration`
  /// (pooled; this record's own if there is none) alarm at this rate, expected
  /// over the output noise or counted.
  std::optional<double> false_rate;
  /// Fault-free runs that set r_t for `false_rate`, as sfd-simulate sets it from
  /// fault-free runs of the scenario. Same inputs' sizes and output noise.
  std::vector<DetectionRecord> calibration;
  int transient = 0;                ///< samples before this one are not counted
  /// Half-widths a_c of independent uniform noises on [−a_c, a_c] that are added
  /// to y at every sample, one per noise channel, and are left out of `y`. When
  /// given, the rates are their expectation over these noises. Exact for noise
  /// that only enters the output (the plant's nonlinearity never sees it) and
  /// for the stationary residual: the noise before k = 0 counts as if it were there.
  std::vector<double> output_noise;
  std::string label;
};

/// Fractions (0…1) of faulty samples without alarm and fault-free samples with one.
/// A class without samples (no faulty sample, say) has rate 0 here, so that it adds
/// nothing to the objective; `faulty` and `fault_free` tell such a rate from a true 0.
struct RecordRates {
  double missed = 0, false_alarms = 0;
  double threshold = 0;             ///< the r_t they were counted at
  double faulty = 0, fault_free = 0;  ///< the samples counted: the rates' denominators
};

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
  FrequencyBand disturbance_band{0, 0};       ///< {0, 0}: [0, π/T]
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

/// One thread's scratch for the expected rates; it only allocates while growing.
struct NoiseScratch {
  VectorXd v, next;
  std::vector<double> halfwidths;
  BoxSumDistribution noise;
};

/// The distribution of the residual's part from uniform output noises of
/// half-widths a_c: n(k) = Σ_j h_j Σ_c a_c U_c(k − j) with the noise's impulse
/// response h_0 = 1, h_j = −c·Φ^(j−1) g (j ≥ 1), up to `length` terms or until
/// the terms are negligible (below 1e-7 relative).
inline void residual_noise(const ResidualKernel& k, const std::vector<double>& amplitudes, Eigen::Index length,
                           NoiseScratch& s) {
  s.halfwidths.clear();
  auto add = [&](double h) {
    for (double a : amplitudes) s.halfwidths.push_back(a * h);
  };
  add(1);
  s.v = k.g;
  const double c_norm = k.c.cwiseAbs().sum();
  for (Eigen::Index j = 1; j < length; ++j) {
    add(-k.c.dot(s.v));
    if (c_norm * s.v.cwiseAbs().maxCoeff() <= 1e-7) break;  // |h_j| ≤ 1e-7 h_0 from here on (for a normal Φ)
    s.next.noalias() = k.Phi * s.v;
    s.v.swap(s.next);
  }
  s.noise.build(s.halfwidths);
}

/// Missed and false fractions expected over the noise n: an alarm at k has
/// probability P(|r(k) + n| > r_t) for the noise-free residual r(k).
inline RecordRates expected_rates(const DetectionRecord& rec, const VectorXd& r, const BoxSumDistribution& n, double rt,
                                  double faulty, double fault_free) {
  double missed = 0, false_alarms = 0;
  for (Eigen::Index i = rec.transient; i < r.size(); ++i) {
    const unsigned char c = rec.faulty[std::size_t(i)];
    if (c == 2) continue;
    const double alarm = 1 - n.cdf(rt - r(i)) + n.cdf(-rt - r(i));
    if (c == 1) missed += 1 - alarm;
    else false_alarms += alarm;
  }
  return {faulty > 0 ? missed / faulty : 0, fault_free > 0 ? false_alarms / fault_free : 0, rt, faulty, fault_free};
}

/// φ(t) = the mean over fault-free residual samples r of P(|r + n| > t), and
/// dφ/dt = −mean(f(t − r) + f(−t − r)).
inline std::pair<double, double> expected_false_rate(const std::vector<double>& fault_free,
                                                     const BoxSumDistribution& n, double t) {
  double rate = 0, slope = 0;
  for (double r : fault_free) {
    rate += 1 - n.cdf(t - r) + n.cdf(-t - r);
    slope -= n.density(t - r) + n.density(-t - r);
  }
  return {rate / double(fault_free.size()), slope / double(fault_free.size())};
}

/// The smallest r_t at which the expected false-alarm rate over fault-free
/// residual samples (at least one) is `rate`. φ falls continuously from 1 at
/// t = 0 to 0 at t = max|r| + S, so a Newton step kept inside the bracket (else
/// bisection) finds it; φ is piecewise linear, so it ends in a few steps.
inline double expected_threshold(const std::vector<double>& fault_free, const BoxSumDistribution& n, double rate) {
  double lo = 0, hi = 0;
  for (double r : fault_free) hi = std::max(hi, std::abs(r));
  hi += n.support();
  if (rate <= 0) return hi;  // no false alarm at all: beyond every sample's noise
  double t = (lo + hi) / 2;
  for (int iteration = 0; iteration < 100; ++iteration) {
    const auto [phi, slope] = expected_false_rate(fault_free, n, t);
    if (std::abs(phi - rate) <= 1e-12) break;
    (phi > rate ? lo : hi) = t;
    if (hi - lo <= 1e-15 * hi) break;
    const double newton = slope < 0 ? t - (phi - rate) / slope : lo;
    t = newton > lo && newton < hi ? newton : (lo + hi) / 2;
  }
  return t;
}

/// Faulty and fault-free samples of a record from its transient on (the rates' denominators).
inline std::pair<double, double> sample_classes(const DetectionRecord& rec) {
  double faulty = 0, fault_free = 0;
  for (std::size_t k = std::size_t(rec.transient); k < rec.faulty.size(); ++k)
    if (rec.faulty[k] != 2) (rec.faulty[k] ? faulty : fault_free) += 1;
  return {faulty, fault_free};
}

/// Missed and false fractions at r_t; soft > 0 uses the logistic surrogate of relative width `soft`.
inline RecordRates rates_from_magnitudes(const DetectionRecord& rec, const VectorXd& mag, double rt, double faulty,
                                         double fault_free, double soft) {
  double missed = 0, false_alarms = 0;
  const double width = soft * rt;
  for (Eigen::Index i = rec.transient; i < mag.size(); ++i) {
    const unsigned char c = rec.faulty[std::size_t(i)];
    if (c == 2) continue;
    const double alarm = width > 0 ? 1 / (1 + std::exp(-(mag(i) - rt) / width)) : double(mag(i) > rt);
    if (c == 1) missed += 1 - alarm;
    else false_alarms += alarm;
  }
  return {faulty > 0 ? missed / faulty : 0, fault_free > 0 ? false_alarms / fault_free : 0, rt, faulty, fault_free};
}

/// Appends the record's fault-free residual samples (from its transient on).
inline void append_fault_free(const DetectionRecord& rec, const VectorXd& r, std::vector<double>& out) {
  for (Eigen::Index i = rec.transient; i < r.size(); ++i)
    if (rec.faulty[std::size_t(i)] == 0) out.push_back(r(i));
}

/// B u(k) of a record and of its calibration runs, computed once.
struct PreparedRecord {
  const DetectionRecord* record = nullptr;
  MatrixXd Bu;
  std::vector<MatrixXd> calibration_Bu;
  double faulty = 0, fault_free = 0;
};

template <typename Model>
PreparedRecord prepare_record(const Model& model, const DetectionRecord& rec) {
  PreparedRecord p;
  p.record = &rec;
  p.Bu = model.B * rec.u.transpose();
  for (const auto& c : rec.calibration) p.calibration_Bu.push_back(model.B * c.u.transpose());
  std::tie(p.faulty, p.fault_free) = sample_classes(rec);
  return p;
}

/// One thread's scratch for scoring records; `noise_of` names the record whose
/// noise distribution `noise` holds (reset it for new gains).
struct RecordScratch {
  VectorXd residual, calibration_residual;
  std::vector<double> fault_free;
  NoiseScratch noise;
  const DetectionRecord* noise_of = nullptr;
};

/// A record's threshold (by its rule) and rates for the observer `k`: hard
/// (soft = 0), soft, or expected over its output noise. No allocation once the
/// scratch has grown.
inline RecordRates score_record(const ResidualKernel& k, const PreparedRecord& p, double soft, RecordScratch& s) {
  const DetectionRecord& rec = *p.record;
  s.residual.resize(rec.y.size());
  residuals(k, p.Bu, rec.y, s.residual);
  const bool noisy = !rec.output_noise.empty();
  // Records of one system share their noise: its distribution is built once.
  if (noisy && (!s.noise_of || s.noise_of->output_noise != rec.output_noise || s.noise_of->y.size() != rec.y.size())) {
    residual_noise(k, rec.output_noise, rec.y.size(), s.noise);
    s.noise_of = &rec;
  }
  double rt = rec.threshold;
  if (rec.false_rate) {
    s.fault_free.clear();
    if (rec.calibration.empty()) append_fault_free(rec, s.residual, s.fault_free);
    for (std::size_t j = 0; j < rec.calibration.size(); ++j) {
      s.calibration_residual.resize(rec.calibration[j].y.size());
      residuals(k, p.calibration_Bu[j], rec.calibration[j].y, s.calibration_residual);
      append_fault_free(rec.calibration[j], s.calibration_residual, s.fault_free);
    }
    if (noisy) {
      rt = expected_threshold(s.fault_free, s.noise.noise, *rec.false_rate);
    } else {
      for (double& v : s.fault_free) v = std::abs(v);
      rt = threshold_for_false_rate_in_place(s.fault_free, *rec.false_rate);
    }
  }
  if (noisy) return expected_rates(rec, s.residual, s.noise.noise, rt, p.faulty, p.fault_free);
  s.residual = s.residual.cwiseAbs();
  return rates_from_magnitudes(rec, s.residual, rt, p.faulty, p.fault_free, soft);
}

/// Checks a record: sizes, finite samples, its output noise and threshold rule
/// (`where` names it in messages), and its calibration runs the same way.
inline void check_record(const DetectionRecord& rec, Eigen::Index inputs, const std::string& where) {
  using sfd::detail::raise;
  const Eigen::Index K = rec.y.size();
  sfd::detail::check_matrix(where + ".u", rec.u, K, inputs);
  sfd::detail::check_finite(where + ".y", rec.y);
  if (rec.faulty.size() != std::size_t(K)) raise(where + ".faulty", "has ", rec.faulty.size(), " entries for ", K, " samples");
  for (std::size_t k = 0; k < rec.faulty.size(); ++k)
    if (rec.faulty[k] > 2) raise(where + ".faulty[" + std::to_string(k) + "]", "must be 0, 1 or 2, got ", int(rec.faulty[k]));
  if (rec.transient < 0 || rec.transient >= K) raise(where + ".transient", "must lie in [0, ", K, "), got ", rec.transient);
  for (double a : rec.output_noise)
    if (!(a >= 0) || !std::isfinite(a)) raise(where + ".output_noise", "must be finite and >= 0, got ", a);
  if (!rec.false_rate) {
    if (!(rec.threshold > 0) || !std::isfinite(rec.threshold))
      raise(where + ".threshold", "must be finite and > 0, got ", rec.threshold);
    return;
  }
  if (!(*rec.false_rate >= 0 && *rec.false_rate < 1))
    raise(where + ".false_rate", "must lie in [0, 1), got ", *rec.false_rate);
  double fault_free = 0;
  for (std::size_t j = 0; j < rec.calibration.size(); ++j) {
    const auto& c = rec.calibration[j];
    const std::string cw = where + ".calibration[" + std::to_string(j) + "]";
    sfd::detail::check_matrix(cw + ".u", c.u, c.y.size(), inputs);
    sfd::detail::check_finite(cw + ".y", c.y);
    if (c.faulty.size() != std::size_t(c.y.size())) raise(cw + ".faulty", "has ", c.faulty.size(), " entries for ", c.y.size(), " samples");
    if (c.transient < 0 || c.transient > c.y.size()) raise(cw + ".transient", "must lie in [0, ", c.y.size(), "], got ", c.transient);
    if (c.output_noise != rec.output_noise) raise(cw + ".output_noise", "must be the record's own output noise");
    fault_free += sample_classes(c).second;
  }
  if (rec.calibration.empty()) fault_free = sample_classes(rec).second;
  if (fault_free == 0) raise(where + ".false_rate", "needs fault-free samples to set the threshold on, there are none");
}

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

/// Hard-threshold rates of given gains on a record (the evaluation counterpart
/// of the design objective), or their expectation over the record's output
/// noise if it gives one, at the record's threshold rule. Throws sfd::Error for
/// sizes or a rule that do not fit.
template <typename Dims>
RecordRates record_rates(const NominalModel<double, Dims>& model, const DynamicGains& gains,
                         const DetectionRecord& rec) {
  gains.validate(model.Al.rows(), model.C.rows());
  if (model.C.rows() != 1) sfd::detail::raise("C", "record rates need one output, the plant has ", model.C.rows());
  detail::check_record(rec, model.B.cols(), "record");
  detail::RecordScratch scratch;
  return detail::score_record(residual_kernel(model.Al, model.C, gains), detail::prepare_record(model, rec), 0,
                              scratch);
}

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
  if (o.disturbance_band.low == 0 && o.disturbance_band.high == 0) o.disturbance_band = FrequencyBand::full(T);
  o.disturbance_band.validate(T, "disturbance_band");
  o.fault_band.validate(T, "fault_band");
  const MatrixXd K1_assigned = zero_assignment_K1(o.frequencies, T);  // validates the frequencies

  const Eigen::Index n = model.Al.rows();
  std::vector<detail::PreparedRecord> prepared;
  double total_faulty = 0, total_free = 0;
  for (std::size_t i = 0; i < training.size(); ++i) {
    detail::check_record(training[i], model.B.cols(), "training[" + std::to_string(i) + "]");
    auto p = detail::prepare_record(model, training[i]);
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
    thread_local detail::RecordScratch scratch;  // one per thread
    scratch.noise_of = nullptr;                  // new gains, new noise distribution
    double total = 0;
    for (const auto& p : prepared) {
      const RecordRates r = detail::score_record(kernel, p, soft, scratch);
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
    Problem prob;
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
  res.index = performance_index(e, o.disturbance_band, o.fault_band, T, poles);
  res.limit = design_limit(model, o.fault_band, T);
  res.no_bound = bound_missing(model.C.rows(), o.disturbance_band, o.fault_band);
  res.ratio = bound_ratio(res.index, res.limit, res.no_bound);
  res.warnings =
      design::detail::design_warnings(res.index, res.spectral_radius, o.rho_max, o.disturbance_band, o.fault_band);
  return res;
}

}  // namespace sfd::design
