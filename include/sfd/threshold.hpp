#pragma once
/// \file threshold.hpp
/// Alarm thresholds chosen from fault-free residuals.

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

#include "error.hpp"

namespace sfd {

/// The smallest r_t with at most a fraction `false_rate` of the fault-free
/// samples above it (alarm when ‖r‖ > r_t): an empirical quantile. Throws
/// sfd::Error for no samples, a rate outside [0, 1) or non-finite samples.
/// Reorders the samples (the by-value overload below does not).
inline double threshold_for_false_rate_in_place(std::vector<double>& fault_free_norms, double false_rate) {
  if (fault_free_norms.empty()) detail::raise("threshold", "needs fault-free samples");
  if (!(false_rate >= 0 && false_rate < 1)) detail::raise("false_rate", "must lie in [0, 1), got ", false_rate);
  for (double v : fault_free_norms)
    if (!std::isfinite(v)) detail::raise("threshold", "a fault-free residual sample is not finite");
  const std::size_t N = fault_free_norms.size();
  const std::size_t allowed = std::size_t(std::floor(false_rate * double(N)));  // samples that may exceed r_t
  const std::size_t at = N - 1 - allowed;
  std::nth_element(fault_free_norms.begin(), fault_free_norms.begin() + std::ptrdiff_t(at), fault_free_norms.end());
  return fault_free_norms[at];
}

inline double threshold_for_false_rate(std::vector<double> fault_free_norms, double false_rate) {
  return threshold_for_false_rate_in_place(fault_free_norms, false_rate);
}

/// r_t = factor · max ‖r‖ over the fault-free samples (factor ≥ 1 leaves no false alarm there).
inline double threshold_from_peak(const std::vector<double>& fault_free_norms, double factor) {
  if (fault_free_norms.empty()) detail::raise("threshold", "needs fault-free samples");
  if (!(factor > 0) || !std::isfinite(factor)) detail::raise("max_factor", "must be finite and > 0, got ", factor);
  double m = 0;
  for (double v : fault_free_norms) {
    if (!std::isfinite(v)) detail::raise("threshold", "a fault-free residual sample is not finite");
    m = std::max(m, v);
  }
  return factor * m;
}

/// How an alarm threshold is set: a fixed r_t, the r_t of a target false-alarm
/// rate on fault-free residual samples (threshold_for_false_rate), or a factor
/// on their peak (threshold_from_peak).
struct ThresholdRule {
  enum class Kind { Fixed, FalseRate, PeakFactor };
  Kind kind = Kind::Fixed;
  double value = 0;  ///< r_t, the target rate in [0, 1), or the factor > 0
};

/// A rule applied to fault-free samples that arrive one at a time, in memory
/// that does not grow with them: a rate keeps only the floor(rate·count) + 1
/// largest (the quantile is the smallest of those, the value
/// threshold_for_false_rate finds in the whole pool), a factor only the largest.
/// `count` is how many samples will come.
class ThresholdCalibration {
 public:
  /// Throws sfd::Error for a rate outside [0, 1), a factor that is not finite and > 0, or a negative r_t.
  ThresholdCalibration(const ThresholdRule& rule, std::size_t count) : rule_(rule) {
    if (!std::isfinite(rule.value)) detail::raise("threshold", "must be finite, got ", rule.value);
    if (rule.kind == ThresholdRule::Kind::FalseRate && !(rule.value >= 0 && rule.value < 1))
      detail::raise("false_rate", "must lie in [0, 1), got ", rule.value);
    if (rule.kind == ThresholdRule::Kind::PeakFactor && !(rule.value > 0))
      detail::raise("max_factor", "must be finite and > 0, got ", rule.value);
    if (rule.kind == ThresholdRule::Kind::Fixed && rule.value < 0)
      detail::raise("threshold", "must be >= 0, got ", rule.value);
    keep_ = rule.kind == ThresholdRule::Kind::FalseRate ? std::size_t(std::floor(rule.value * double(count))) + 1 : 1;
  }

  /// One fault-free ‖r‖ (or its moving RMS). Throws sfd::Error if it is not finite.
  void add(double v) {
    if (!std::isfinite(v)) detail::raise("threshold", "a fault-free residual sample is not finite");
    if (rule_.kind == ThresholdRule::Kind::Fixed) return;
    if (largest_.size() < keep_) {
      largest_.push_back(v);
      std::push_heap(largest_.begin(), largest_.end(), std::greater<double>());
    } else if (v > largest_.front()) {
      std::pop_heap(largest_.begin(), largest_.end(), std::greater<double>());
      largest_.back() = v;
      std::push_heap(largest_.begin(), largest_.end(), std::greater<double>());
    }
  }

  /// r_t. Throws sfd::Error when a rule that needs fault-free samples got none.
  double threshold() const {
    if (rule_.kind == ThresholdRule::Kind::Fixed) return rule_.value;
    if (largest_.empty()) detail::raise("threshold", "needs fault-free samples");
    return rule_.kind == ThresholdRule::Kind::FalseRate ? largest_.front() : rule_.value * largest_.front();
  }

 private:
  ThresholdRule rule_;
  std::size_t keep_ = 1;
  std::vector<double> largest_;  // a min-heap of the largest samples so far
};

}  // namespace sfd
