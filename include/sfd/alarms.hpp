#pragma once
/// \file alarms.hpp
/// Missed- and false-alarm rates of a residual against a threshold (docs/method.md §5.1).

#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "error.hpp"

namespace sfd {

/// Counts behind the rates; rates are NaN when their denominator is 0.
struct AlarmRates {
  std::size_t faulty = 0;        ///< m_a: samples with f ≠ 0 after the transient
  std::size_t missed = 0;        ///< m_l: faulty samples without alarm
  std::size_t fault_free = 0;    ///< n_a: samples with f = 0 after the transient
  std::size_t false_alarms = 0;  ///< m_w: fault-free samples with an alarm
  double missed_rate() const { return faulty ? double(missed) / double(faulty) : quiet_nan(); }
  double false_rate() const { return fault_free ? double(false_alarms) / double(fault_free) : quiet_nan(); }

 private:
  static double quiet_nan() { return std::numeric_limits<double>::quiet_NaN(); }
};

/// Alarm at k when residual_norm[k] > threshold; samples k < transient are
/// excluded. `fault_active[k]` says whether any fault is non-zero at k.
/// Throws sfd::Error on unequal lengths, a negative or non-finite threshold.
inline AlarmRates alarm_rates(const std::vector<double>& residual_norm, const std::vector<bool>& fault_active,
                              double threshold, std::size_t transient) {
  if (residual_norm.size() != fault_active.size())
    detail::raise("fault_active", "has ", fault_active.size(), " samples, the residual has ", residual_norm.size());
  if (!(threshold >= 0) || !std::isfinite(threshold))
    detail::raise("threshold", "must be finite and >= 0, got ", threshold);
  AlarmRates a;
  for (std::size_t k = transient; k < residual_norm.size(); ++k) {
    const bool alarm = residual_norm[k] > threshold;
    if (fault_active[k]) {
      ++a.faulty;
      if (!alarm) ++a.missed;
    } else {
      ++a.fault_free;
      if (alarm) ++a.false_alarms;
    }
  }
  return a;
}

}  // namespace sfd
