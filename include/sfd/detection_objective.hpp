#pragma once
/// \file detection_objective.hpp
/// What the detection-oriented design (design/detection_design.hpp) scores,
/// without the search: records of what an observer sees and the truth, and
/// the missed- and false-alarm rates of given gains on them — counted at a
/// hard threshold, or (one output) expected over uniform output noise
/// (docs/method.md §6), with the threshold fixed or set for a target
/// false-alarm rate. For several outputs an alarm is ‖r(k)‖ > r_t, as in the
/// evaluation.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <optional>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "batch_residual.hpp"
#include "box_sum_distribution.hpp"
#include "detail/checks.hpp"
#include "error.hpp"
#include "multi_output_residual.hpp"
#include "observer.hpp"
#include "plant.hpp"
#include "pole_zero_residual.hpp"
#include "threshold.hpp"

namespace sfd {

/// One record to train (or evaluate) on: what the observer sees, and the truth.
struct DetectionRecord {
  MatrixXd u;                       ///< samples × nu
  MatrixXd y;                       ///< samples × p (the outputs)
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
  /// One output only: for several, the noise stays in `y` (seeded runs).
  std::vector<double> output_noise;
  /// The record's share of the objective relative to the others' (> 0): a
  /// record's rates count weight / (sum of the weights).
  double weight = 1;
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

namespace detail {

/// One thread's scratch for the expected rates; it only allocates while growing.
struct NoiseScratch {
  VectorXd v, next, impulse;
  std::vector<double> halfwidths;
  BoxSumDistribution noise;
};

/// Impulse-response terms below this (relative to h_0 = 1) are left out of the noise.
inline constexpr double negligible_noise_term = 1e-9;

/// The distribution of the residual's part from uniform output noises of
/// half-widths a_c: n(k) = Σ_j h_j Σ_c a_c U_c(k − j), h the impulse response
/// of R(z) (h_0 = 1), `terms` of it, without its negligible tail.
inline void noise_of_impulse_response(const double* h, Eigen::Index terms, const std::vector<double>& amplitudes,
                                      NoiseScratch& s) {
  while (terms > 1 && std::abs(h[terms - 1]) < negligible_noise_term) --terms;
  s.halfwidths.clear();
  for (Eigen::Index j = 0; j < terms; ++j)
    for (double a : amplitudes) s.halfwidths.push_back(a * h[j]);
  s.noise.build(s.halfwidths);
}

/// The noise distribution for the observer `k`: h_0 = 1, h_j = −c·Φ^(j−1) g
/// (j ≥ 1), up to `length` terms, or fewer once Φ's state is too small to
/// give a term above negligible_noise_term again (for a normal Φ).
inline void residual_noise(const ResidualKernel& k, const std::vector<double>& amplitudes, Eigen::Index length,
                           NoiseScratch& s) {
  if (s.impulse.size() < std::max<Eigen::Index>(length, 1)) s.impulse.resize(std::max<Eigen::Index>(length, 1));
  s.impulse(0) = 1;
  s.v = k.g;
  const double c_norm = k.c.cwiseAbs().sum();
  Eigen::Index j = 1;
  for (; j < length; ++j) {
    s.impulse(j) = -k.c.dot(s.v);
    if (c_norm * s.v.cwiseAbs().maxCoeff() <= 1e-3 * negligible_noise_term) break;
    s.next.noalias() = k.Phi * s.v;
    s.v.swap(s.next);
  }
  noise_of_impulse_response(s.impulse.data(), std::min(j + 1, length), amplitudes, s);
}

/// The same for the pole-zero filter: h = R's impulse response, ã filtered,
/// over a window doubled until its last quarter is negligible (or the record's length).
inline void residual_noise(const PoleZeroFilter& f, const VectorXd& output_polynomial,
                           const std::vector<double>& amplitudes, Eigen::Index length, NoiseScratch& s) {
  if (s.impulse.size() < length) s.impulse.resize(length);
  Eigen::Index window = std::min<Eigen::Index>(length, 256);
  for (;;) {
    auto h = s.impulse.head(window);
    h.setZero();
    const Eigen::Index taps = std::min(window, output_polynomial.size());
    h.head(taps) = output_polynomial.head(taps);
    f.apply(h);
    if (window == length || h.tail(window / 4).cwiseAbs().maxCoeff() < 1e-3 * negligible_noise_term) break;
    window = std::min(length, 2 * window);
  }
  noise_of_impulse_response(s.impulse.data(), window, amplitudes, s);
}

/// The probability of an alarm at a residual sample r for threshold r_t, and
/// (when Derivatives) its derivatives by r and by r_t. The one rule of the
/// objective, its threshold solve and its gradient.
struct AlarmProbability {
  double p = 0, by_r = 0, by_rt = 0;
};

/// Expected over the noise n: P(|r + n| > r_t) = 1 − F(r_t − r) + F(−r_t − r).
template <bool Derivatives>
AlarmProbability expected_alarm(const BoxSumDistribution& n, double r, double rt) {
  AlarmProbability a;
  a.p = 1 - n.cdf(rt - r) + n.cdf(-rt - r);
  if constexpr (Derivatives) {
    const double up = n.density(rt - r), down = n.density(-rt - r);
    a.by_r = up - down;
    a.by_rt = -up - down;
  }
  return a;
}

/// The logistic step σ((|r| − r_t)/w) of width w > 0.
template <bool Derivatives>
AlarmProbability soft_alarm(double r, double rt, double width) {
  AlarmProbability a;
  a.p = 1 / (1 + std::exp(-(std::abs(r) - rt) / width));
  if constexpr (Derivatives) {
    const double slope = a.p * (1 - a.p) / width;
    a.by_r = slope * (r >= 0 ? 1 : -1);
    a.by_rt = -slope * std::abs(r) / rt;  // w = s r_t: (|r| − r_t)/w = |r|/(s r_t) − 1/s
  }
  return a;
}

/// Missed and false fractions expected over the noise n: an alarm at k has
/// probability P(|r(k) + n| > r_t) for the noise-free residual r(k).
inline RecordRates expected_rates(const DetectionRecord& rec, const VectorXd& r, const BoxSumDistribution& n, double rt,
                                  double faulty, double fault_free) {
  double missed = 0, false_alarms = 0;
  for (Eigen::Index i = rec.transient; i < r.size(); ++i) {
    const unsigned char c = rec.faulty[std::size_t(i)];
    if (c == 2) continue;
    const double alarm = expected_alarm<false>(n, r(i), rt).p;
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
    const AlarmProbability a = expected_alarm<true>(n, r, t);
    rate += a.p;
    slope += a.by_rt;
  }
  return {rate / double(fault_free.size()), slope / double(fault_free.size())};
}

/// The smallest r_t at which the expected false-alarm rate over fault-free
/// residual samples (at least one) is `rate`. φ falls continuously from 1 at
/// t = 0 to 0 at t = max|r| + S, so a Newton step kept inside the bracket (else
/// bisection) finds it in a few steps (φ is smooth between grid points of the noise CDF).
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
    const double alarm = width > 0 ? soft_alarm<false>(mag(i), rt, width).p : double(mag(i) > rt);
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

/// What the residual of a record and of its calibration runs is made from,
/// computed once: B u(k) for the observer's recursion, and the prediction
/// error s of pole_zero_residual.hpp for the pole-zero filter.
struct PreparedRecord {
  const DetectionRecord* record = nullptr;
  MatrixXd Bu;
  std::vector<MatrixXd> calibration_Bu;
  VectorXd s;
  std::vector<VectorXd> calibration_s;
  MatrixXd Yt;                          ///< yᵀ (p × samples), for OutputKernel
  std::vector<MatrixXd> calibration_Yt;
  double faulty = 0, fault_free = 0;
};

template <typename Model>
PreparedRecord prepare_record(const Model& model, const DetectionRecord& rec,
                              const PredictionError* prediction = nullptr) {
  PreparedRecord p;
  p.record = &rec;
  p.Bu = model.B * rec.u.transpose();
  for (const auto& c : rec.calibration) p.calibration_Bu.push_back(model.B * c.u.transpose());
  if (prediction) {
    prediction->apply(rec.u, rec.y.col(0), p.s);
    for (const auto& c : rec.calibration) prediction->apply(c.u, c.y.col(0), p.calibration_s.emplace_back());
  }
  p.Yt = rec.y.transpose();
  for (const auto& c : rec.calibration) p.calibration_Yt.push_back(c.y.transpose());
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

/// The residuals of the observer's recursion (batch_residual.hpp).
struct KernelResiduals {
  const ResidualKernel& kernel;
  void record(const PreparedRecord& p, VectorXd& out) const {
    out.resize(p.record->y.rows());
    residuals(kernel, p.Bu, p.record->y.col(0), out);
  }
  void calibration(const PreparedRecord& p, std::size_t j, VectorXd& out) const {
    out.resize(p.record->calibration[j].y.rows());
    residuals(kernel, p.calibration_Bu[j], p.record->calibration[j].y.col(0), out);
  }
  void noise(const DetectionRecord& rec, NoiseScratch& s) const {
    residual_noise(kernel, rec.output_noise, rec.y.rows(), s);
  }
};

/// The norms ‖r(k)‖ of the residuals for any number of outputs
/// (multi_output_residual.hpp); for records without output noise (check_record
/// refuses it for several outputs).
struct OutputResiduals {
  const OutputKernel& kernel;
  void record(const PreparedRecord& p, VectorXd& out) const { norms(p.Bu, p.Yt, out); }
  void calibration(const PreparedRecord& p, std::size_t j, VectorXd& out) const {
    norms(p.calibration_Bu[j], p.calibration_Yt[j], out);
  }
  void noise(const DetectionRecord&, NoiseScratch&) const {}
  void norms(const MatrixXd& Bu, const MatrixXd& Yt, VectorXd& out) const {
    thread_local MatrixXd R;
    output_residuals(kernel, Bu, Yt, R);
    out = R.colwise().norm().transpose();
  }
};

/// The residuals of the pole-zero filter (pole_zero_residual.hpp): the same
/// numbers (to rounding) from the poles alone.
struct FilterResiduals {
  const PoleZeroFilter& filter;
  const VectorXd& output_polynomial;
  void record(const PreparedRecord& p, VectorXd& out) const {
    out = p.s;
    filter.apply(out);
  }
  void calibration(const PreparedRecord& p, std::size_t j, VectorXd& out) const {
    out = p.calibration_s[j];
    filter.apply(out);
  }
  void noise(const DetectionRecord& rec, NoiseScratch& s) const {
    residual_noise(filter, output_polynomial, rec.output_noise, rec.y.rows(), s);
  }
};

/// A record's threshold (by its rule) and rates for the residuals of `source`:
/// hard (soft = 0), soft, or expected over its output noise. No allocation
/// once the scratch has grown.
template <typename Source>
RecordRates score_record(const Source& source, const PreparedRecord& p, double soft, RecordScratch& s) {
  const DetectionRecord& rec = *p.record;
  source.record(p, s.residual);
  const bool noisy = !rec.output_noise.empty();
  // Records of one system share their noise: its distribution is built once.
  if (noisy && (!s.noise_of || s.noise_of->output_noise != rec.output_noise || s.noise_of->y.size() != rec.y.size())) {
    source.noise(rec, s.noise);
    s.noise_of = &rec;
  }
  double rt = rec.threshold;
  if (rec.false_rate) {
    s.fault_free.clear();
    if (rec.calibration.empty()) append_fault_free(rec, s.residual, s.fault_free);
    for (std::size_t j = 0; j < rec.calibration.size(); ++j) {
      source.calibration(p, j, s.calibration_residual);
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

/// One thread's scratch for the gradient on ‖r‖.
struct OutputGradientScratch {
  MatrixXd R, W, Lambda, mu;
  VectorXd norm, by_norm;
  std::vector<MatrixXd> cal_R, cal_W;
  std::vector<VectorXd> cal_norm;
  std::vector<double> fault_free;
};

/// Checks a record: sizes, finite samples, its output noise and threshold rule
/// (`where` names it in messages), and its calibration runs the same way.
inline void check_record(const DetectionRecord& rec, Eigen::Index inputs, Eigen::Index outputs,
                         const std::string& where) {
  using sfd::detail::raise;
  const Eigen::Index K = rec.y.rows();
  if (rec.y.cols() != outputs) raise(where + ".y", "has ", rec.y.cols(), " columns for ", outputs, " outputs");
  sfd::detail::check_matrix(where + ".u", rec.u, K, inputs);
  sfd::detail::check_finite(where + ".y", rec.y);
  if (rec.faulty.size() != std::size_t(K)) raise(where + ".faulty", "has ", rec.faulty.size(), " entries for ", K, " samples");
  for (std::size_t k = 0; k < rec.faulty.size(); ++k)
    if (rec.faulty[k] > 2) raise(where + ".faulty[" + std::to_string(k) + "]", "must be 0, 1 or 2, got ", int(rec.faulty[k]));
  if (rec.transient < 0 || rec.transient >= K) raise(where + ".transient", "must lie in [0, ", K, "), got ", rec.transient);
  if (!(rec.weight > 0) || !std::isfinite(rec.weight)) raise(where + ".weight", "must be finite and > 0, got ", rec.weight);
  for (double a : rec.output_noise)
    if (!(a >= 0) || !std::isfinite(a)) raise(where + ".output_noise", "must be finite and >= 0, got ", a);
  if (outputs > 1 && !rec.output_noise.empty())
    raise(where + ".output_noise", "the rates expected over output noise need one output (the plant has ", outputs,
          "); keep the noise in y");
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
    if (c.y.cols() != outputs) raise(cw + ".y", "has ", c.y.cols(), " columns for ", outputs, " outputs");
    sfd::detail::check_matrix(cw + ".u", c.u, c.y.rows(), inputs);
    sfd::detail::check_finite(cw + ".y", c.y);
    if (c.faulty.size() != std::size_t(c.y.rows())) raise(cw + ".faulty", "has ", c.faulty.size(), " entries for ", c.y.rows(), " samples");
    if (c.transient < 0 || c.transient > c.y.rows()) raise(cw + ".transient", "must lie in [0, ", c.y.rows(), "], got ", c.transient);
    if (c.output_noise != rec.output_noise) raise(cw + ".output_noise", "must be the record's own output noise");
    fault_free += sample_classes(c).second;
  }
  if (rec.calibration.empty()) fault_free = sample_classes(rec).second;
  if (fault_free == 0) raise(where + ".false_rate", "needs fault-free samples to set the threshold on, there are none");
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
  detail::check_record(rec, model.B.cols(), model.C.rows(), "record");
  detail::RecordScratch scratch;
  const auto prepared = detail::prepare_record(model, rec);
  if (model.C.rows() > 1) {
    const auto kernel = output_kernel(model.Al, model.C, gains);
    return detail::score_record(detail::OutputResiduals{kernel}, prepared, 0, scratch);
  }
  const auto kernel = residual_kernel(model.Al, model.C, gains);
  return detail::score_record(detail::KernelResiduals{kernel}, prepared, 0, scratch);
}


/// The detection design's objective on a set of records: the weighted mean
/// over the records of missed + false rates, in percentage points, for an
/// observer's gains. The records must outlive the objective. Evaluations may
/// run on several threads at once (each thread has its own scratch).
class DetectionObjective {
 public:
  /// Throws sfd::Error for records that do not fit the model (named
  /// `where`[i]), none at all, or none with faulty or fault-free samples.
  template <typename Dims>
  DetectionObjective(const NominalModel<double, Dims>& model, const std::vector<DetectionRecord>& records,
                     double missed_weight = 1, double false_weight = 1, const std::string& where = "training")
      : Al_(model.Al), C_(model.C), missed_weight_(missed_weight), false_weight_(false_weight) {
    using sfd::detail::raise;
    if (model.C.rows() == 1) prediction_.emplace(model);
    if (records.empty()) raise(where, "no training record");
    double faulty = 0, fault_free = 0;
    for (std::size_t i = 0; i < records.size(); ++i) {
      detail::check_record(records[i], model.B.cols(), model.C.rows(), where + "[" + std::to_string(i) + "]");
      total_weight_ += records[i].weight;
      prepared_.push_back(detail::prepare_record(model, records[i], prediction_ ? &*prediction_ : nullptr));
      faulty += prepared_.back().faulty;
      fault_free += prepared_.back().fault_free;
    }
    if (faulty == 0 || fault_free == 0)
      raise(where, "needs faulty and fault-free samples (has ", faulty, " and ", fault_free, ")");
  }

  /// With the logistic surrogate of relative width `soft` (0: hard counts);
  /// records with output noise give their expected rates whatever `soft`.
  /// `per_record`, if given, gets every record's rates appended.
  double operator()(const DynamicGains& gains, double soft, std::vector<RecordRates>* per_record = nullptr) const {
    if (outputs() > 1) return evaluate(output_kernel(Al_, C_, gains), soft, per_record);
    return evaluate(residual_kernel(Al_, C_, gains), soft, per_record);
  }

  Eigen::Index outputs() const { return C_.rows(); }

  /// The same for an observer's residual kernel; allocates nothing once this
  /// thread's scratch has grown.
  double evaluate(const ResidualKernel& kernel, double soft, std::vector<RecordRates>* per_record = nullptr) const {
    return score(detail::KernelResiduals{kernel}, soft, per_record);
  }

  /// The same on ‖r(k)‖ for the observer of any number of outputs.
  double evaluate(const OutputKernel& kernel, double soft, std::vector<RecordRates>* per_record = nullptr) const {
    no_output_noise();
    return score(detail::OutputResiduals{kernel}, soft, per_record);
  }

  /// The same for a one-output design given by its poles and K1's zeros
  /// (pole_zero_residual.hpp), before any gain exists: the pole-space search's
  /// objective, n + 2m multiply-adds a sample.
  double evaluate(const PoleZeroFilter& filter, double soft, std::vector<RecordRates>* per_record = nullptr) const {
    one_output("the pole-zero filter");
    return score(detail::FilterResiduals{filter, prediction_->output_polynomial()}, soft, per_record);
  }

  /// Whether every record carries output noise (so that `soft` changes nothing).
  bool all_noisy() const {
    for (const auto& p : prepared_)
      if (p.record->output_noise.empty()) return false;
    return true;
  }

  /// Each record's output-noise distribution for this filter (an empty one
  /// for a record without output noise): what evaluate() with a gradient holds fixed.
  std::vector<BoxSumDistribution> noise_at(const PoleZeroFilter& filter) const {
    one_output("the pole-zero filter");
    std::vector<BoxSumDistribution> out;
    detail::NoiseScratch s;
    for (const auto& p : prepared_) {
      if (!p.record->output_noise.empty())
        detail::residual_noise(filter, prediction_->output_polynomial(), p.record->output_noise, p.record->y.rows(), s);
      out.push_back(p.record->output_noise.empty() ? BoxSumDistribution{} : s.noise);
    }
    return out;
  }

  /// Whether evaluate() gives a gradient for these records: each has a fixed
  /// threshold, or a target false rate above 0 expected over its output noise
  /// (a counted quantile's derivative is one sample's, not worth following).
  bool has_gradient() const {
    for (const auto& p : prepared_)
      if (p.record->false_rate && (p.record->output_noise.empty() || !(*p.record->false_rate > 0))) return false;
    return true;
  }

  /// The objective of the filter with each record's output-noise distribution
  /// held at `noise` (from noise_at; with noise_at(filter) it is
  /// evaluate(filter, soft)), and its exact gradient with respect to every
  /// stage coefficient, returned by the factors' places in the lists the filter
  /// was paired from (PoleZeroFilter::pair): ∂/∂(b1, b2) of each zero factor,
  /// ∂/∂(a1, a2) of each pole factor. Throws sfd::Error unless has_gradient().
  double evaluate(const PoleZeroFilter& filter, double soft, const std::vector<BoxSumDistribution>& noise,
                  std::vector<std::array<double, 2>>& zero_gradient,
                  std::vector<std::array<double, 2>>& pole_gradient) const {
    one_output("the pole-zero filter");
    if (!has_gradient()) detail::raise("training", "a counted target false rate has no gradient here");
    if (noise.size() != prepared_.size()) detail::raise("noise", "has ", noise.size(), " distributions for ", prepared_.size(), " records");
    int zeros = 0, poles = 0;
    for (const auto& st : filter.stages) {
      zeros = std::max(zeros, st.zero_from + 1);
      poles = std::max(poles, st.pole_from + 1);
    }
    zero_gradient.assign(std::size_t(zeros), {0, 0});
    pole_gradient.assign(std::size_t(poles), {0, 0});
    VectorXd r, lambda, work;
    std::vector<VectorXd> cal_r, cal_lambda;
    std::vector<double> fault_free;
    double total = 0;
    for (std::size_t i = 0; i < prepared_.size(); ++i) {
      const auto& p = prepared_[i];
      const DetectionRecord& rec = *p.record;
      const BoxSumDistribution& n = noise[i];
      const bool noisy = !rec.output_noise.empty();
      if (!noisy && !(soft > 0)) detail::raise("soft", "must be > 0 for the gradient of a record without output noise");
      r = p.s;
      filter.apply(r);
      double rt = rec.threshold;
      cal_r.resize(rec.calibration.size());
      if (rec.false_rate) {  // noisy here (has_gradient)
        fault_free.clear();
        if (rec.calibration.empty()) detail::append_fault_free(rec, r, fault_free);
        for (std::size_t j = 0; j < rec.calibration.size(); ++j) {
          cal_r[j] = p.calibration_s[j];
          filter.apply(cal_r[j]);
          detail::append_fault_free(rec.calibration[j], cal_r[j], fault_free);
        }
        rt = detail::expected_threshold(fault_free, n, *rec.false_rate);
      }
      double d_rt = 0;  // ∂objective/∂r_t
      const double width = soft * rt;
      weigh_alarms(p, share(rec), r.size(), [&](Eigen::Index k) {
        return noisy ? detail::expected_alarm<true>(n, r(k), rt) : detail::soft_alarm<true>(r(k), rt, width);
      }, total, lambda, d_rt);
      if (rec.false_rate) {
        // φ(r_t) = the target over the calibration samples: d r_t = −Σ ∂φ/∂r_j d r_j / φ'(r_t).
        const double slope = detail::expected_false_rate(fault_free, n, rt).second;
        const double scale = slope < 0 ? -d_rt / (slope * double(fault_free.size())) : 0;
        auto add = [&](const DetectionRecord& c, const VectorXd& rc, VectorXd& lc) {
          for (Eigen::Index k = c.transient; k < rc.size(); ++k)
            if (c.faulty[std::size_t(k)] == 0) lc(k) += scale * detail::expected_alarm<true>(n, rc(k), rt).by_r;
        };
        if (rec.calibration.empty()) add(rec, r, lambda);
        cal_lambda.resize(rec.calibration.size());
        for (std::size_t j = 0; j < rec.calibration.size(); ++j) {
          cal_lambda[j] = VectorXd::Zero(cal_r[j].size());
          add(rec.calibration[j], cal_r[j], cal_lambda[j]);
          filter.add_gradient(p.calibration_s[j], cal_r[j], cal_lambda[j], zero_gradient, pole_gradient, work);
        }
      }
      filter.add_gradient(p.s, r, lambda, zero_gradient, pole_gradient, work);
    }
    return total;
  }

  /// The objective at softness `soft` > 0 on ‖r(k)‖ for the observer `k` of
  /// any number of outputs, and its exact gradient by Φ and G into `grad`
  /// (multi_output_residual.hpp; reset here). Records without output noise
  /// only. A counted target false rate's r_t is one fault-free sample's
  /// ‖r‖, and moves with it: the gradient is exact wherever that sample does
  /// not change.
  double evaluate(const OutputKernel& k, double soft, KernelGradient& grad) const {
    using sfd::detail::raise;
    if (!(soft > 0)) raise("soft", "must be > 0 for the gradient on ‖r‖, got ", soft);
    no_output_noise();
    grad.reset(k);
    thread_local detail::OutputGradientScratch s;
    double total = 0;
    for (const auto& p : prepared_) {
      const DetectionRecord& rec = *p.record;
      const MatrixXd& Y = p.Yt;
      output_residuals(k, p.Bu, Y, s.R, &s.W);
      s.norm = s.R.colwise().norm().transpose();
      double rt = rec.threshold;
      // Where r_t comes from (a counted target false rate): calibration run `from` (−1: this record), sample `at`.
      int from = -1;
      Eigen::Index at = -1;
      const std::size_t calibrations = rec.calibration.size();
      s.cal_R.resize(calibrations);
      s.cal_W.resize(calibrations);
      s.cal_norm.resize(calibrations);
      if (rec.false_rate) {
        s.fault_free.clear();
        if (calibrations == 0) detail::append_fault_free(rec, s.norm, s.fault_free);
        for (std::size_t j = 0; j < calibrations; ++j) {
          output_residuals(k, p.calibration_Bu[j], p.calibration_Yt[j], s.cal_R[j], &s.cal_W[j]);
          s.cal_norm[j] = s.cal_R[j].colwise().norm().transpose();
          detail::append_fault_free(rec.calibration[j], s.cal_norm[j], s.fault_free);
        }
        rt = threshold_for_false_rate_in_place(s.fault_free, *rec.false_rate);
        auto find = [&](const DetectionRecord& c, const VectorXd& a) {
          for (Eigen::Index i = c.transient; i < a.size(); ++i)
            if (c.faulty[std::size_t(i)] == 0 && a(i) == rt) return i;
          return Eigen::Index(-1);
        };
        if (calibrations == 0) at = find(rec, s.norm);
        for (std::size_t j = 0; j < calibrations && at < 0; ++j)
          if ((at = find(rec.calibration[j], s.cal_norm[j])) >= 0) from = int(j);
      }
      double d_rt = 0;  // ∂objective/∂r_t
      const double width = soft * rt;
      weigh_alarms(p, share(rec), s.norm.size(),
                   [&](Eigen::Index i) { return detail::soft_alarm<true>(s.norm(i), rt, width); }, total, s.by_norm, d_rt);
      s.Lambda.setZero(s.R.rows(), s.R.cols());
      for (Eigen::Index i = 0; i < s.norm.size(); ++i)
        if (s.norm(i) > 0) s.Lambda.col(i) = (s.by_norm(i) / s.norm(i)) * s.R.col(i);  // ∂‖r‖/∂r = r/‖r‖
      if (at >= 0 && from < 0 && s.norm(at) > 0) s.Lambda.col(at) += (d_rt / s.norm(at)) * s.R.col(at);
      add_kernel_gradient(k, s.W, Y, s.Lambda, grad, s.mu);
      if (from >= 0 && s.cal_norm[std::size_t(from)](at) > 0) {
        const auto j = std::size_t(from);
        s.Lambda.setZero(s.cal_R[j].rows(), s.cal_R[j].cols());
        s.Lambda.col(at) = (d_rt / s.cal_norm[j](at)) * s.cal_R[j].col(at);
        add_kernel_gradient(k, s.cal_W[j], p.calibration_Yt[j], s.Lambda, grad, s.mu);
      }
    }
    return total;
  }

 private:
  /// Adds a record's share of the objective, Σ_k ω_k A_k over its counted
  /// samples' alarm probabilities A_k = alarm(k) (the constant 1 of a missed
  /// alarm, 1 − A_k, included), to `total`; sets ∂/∂r(k) of it in `by_r` (0
  /// where a sample is not counted) and adds ∂/∂r_t to `by_rt`. `share` is the
  /// record's weight in percentage points. The one rule both gradients share.
  template <typename Alarm>
  void weigh_alarms(const detail::PreparedRecord& p, double share, Eigen::Index samples, const Alarm& alarm,
                    double& total, VectorXd& by_r, double& by_rt) const {
    const DetectionRecord& rec = *p.record;
    const double missed_w = p.faulty > 0 ? share * missed_weight_ / p.faulty : 0;
    const double false_w = p.fault_free > 0 ? share * false_weight_ / p.fault_free : 0;
    by_r.setZero(samples);
    for (Eigen::Index k = rec.transient; k < samples; ++k) {
      const unsigned char c = rec.faulty[std::size_t(k)];
      if (c == 2) continue;
      const detail::AlarmProbability a = alarm(k);
      if (c == 1) {
        total += missed_w * (1 - a.p);
        by_r(k) = -missed_w * a.by_r;
        by_rt -= missed_w * a.by_rt;
      } else {
        total += false_w * a.p;
        by_r(k) = false_w * a.by_r;
        by_rt += false_w * a.by_rt;
      }
    }
  }

  void no_output_noise() const {
    for (const auto& p : prepared_)
      if (!p.record->output_noise.empty())
        detail::raise("training", "the residuals on ‖r‖ take records without output noise (it stays in y)");
  }

  void one_output(const char* what) const {
    if (outputs() != 1) detail::raise("C", what, " is for one output, the plant has ", outputs());
  }

  template <typename Source>
  double score(const Source& source, double soft, std::vector<RecordRates>* per_record) const {
    thread_local detail::RecordScratch scratch;  // one per thread
    scratch.noise_of = nullptr;                 // new gains, new noise distribution
    double total = 0;
    for (const auto& p : prepared_) {
      const RecordRates r = detail::score_record(source, p, soft, scratch);
      if (per_record) per_record->push_back(r);
      total += share(*p.record) * (missed_weight_ * r.missed + false_weight_ * r.false_alarms);
    }
    return total;
  }

  /// A record's share of the objective in percentage points.
  double share(const DetectionRecord& rec) const { return 100 * rec.weight / total_weight_; }

  MatrixXd Al_, C_;
  std::optional<PredictionError> prediction_;  // one output
  double missed_weight_, false_weight_, total_weight_ = 0;
  std::vector<detail::PreparedRecord> prepared_;
};

}  // namespace sfd
