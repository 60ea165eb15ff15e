#pragma once
/// \file threshold.hpp
/// Alarm thresholds chosen from fault-free residuals.

#include <algorithm>
#include <cmath>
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

}  // namespace sfd
