#pragma once
/// \file band.hpp
/// A frequency band [low, high] in rad/s, inside [0, π/T] (docs/method.md §4.1).

#include <cmath>
#include <string>

#include "error.hpp"
#include "types.hpp"

namespace sfd {

/// Throws sfd::Error unless T is finite, > 0 and π/T is finite too (a
/// subnormal T would put the Nyquist frequency at +∞).
inline void check_sample_time(double T) {
  if (!(T > 0) || !std::isfinite(T)) detail::raise("sample_time", "must be finite and > 0, got ", T);
  if (!std::isfinite(pi / T)) detail::raise("sample_time", T, " s is so small that pi/T overflows");
}

struct FrequencyBand {
  double low = 0;   ///< rad/s
  double high = 0;  ///< rad/s

  /// The whole unit circle for a real system: [0, π/T].
  static FrequencyBand full(double sample_time) { return {0.0, pi / sample_time}; }

  bool contains(double omega) const { return omega >= low && omega <= high; }

  /// Throws sfd::Error (naming `field`) unless 0 ≤ low ≤ high ≤ π/T, all finite.
  /// A band of one point (low = high) is allowed; high may exceed π/T by rounding (1e-12).
  void validate(double sample_time, const std::string& field = "band") const {
    check_sample_time(sample_time);
    const double nyquist = pi / sample_time;
    if (!std::isfinite(low) || !std::isfinite(high)) detail::raise(field, "limits must be finite, got [", low, ", ", high, "]");
    if (low < 0) detail::raise(field, "low limit must be >= 0, got ", low);
    if (high < low) detail::raise(field, "is empty: high (", high, ") < low (", low, ")");
    if (high > nyquist * (1 + 1e-12))
      detail::raise(field, "high limit ", high, " rad/s is above pi/T = ", nyquist, " rad/s");
  }
};

}  // namespace sfd
