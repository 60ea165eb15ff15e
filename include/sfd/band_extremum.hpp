#pragma once
/// \file band_extremum.hpp
/// The maximum or minimum of a scalar function of frequency over a band,
/// localised: a grid refined near given critical frequencies (e.g. pole
/// angles), then a golden-section refinement of every promising grid extremum.

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "band.hpp"

namespace sfd {

enum class ExtremumStatus {
  Converged,  ///< refined to the requested frequency tolerance
  Unstable,   ///< not computed: the system has ρ(A) ≥ 1 (value is +∞ for a maximum)
  Infinite,   ///< the function is +∞ somewhere on the band (a pole on the circle)
};

/// Where and how accurately an extremum was found.
struct BandExtremum {
  double value = 0;           ///< the extremal value
  double omega = 0;           ///< where it is attained [rad/s]
  double omega_accuracy = 0;  ///< half-width of the final bracket [rad/s]
  double value_accuracy = 0;  ///< largest change of the function across that bracket
  int evaluations = 0;
  ExtremumStatus status = ExtremumStatus::Converged;
};

/// A pole or zero near the unit circle: its frequency [rad/s] and the half-width
/// [rad/s] of the resonance it causes, about (1 − |λ|)/T.
struct CriticalFrequency {
  double omega;
  double width;
};

namespace detail {

/// Grid over the band: `uniform` evenly spaced points, plus points at
/// omega ± width·{0, ¼, ½, 1, 2, 4, 8, 16, 32} around each critical frequency.
inline std::vector<double> band_grid(const FrequencyBand& band, int uniform,
                                     const std::vector<CriticalFrequency>& critical) {
  std::vector<double> w;
  w.reserve(std::size_t(uniform) + 18 * critical.size() + 2);
  const int m = std::max(uniform, 2);
  for (int i = 0; i < m; ++i) w.push_back(band.low + (band.high - band.low) * i / (m - 1));
  static constexpr double offsets[] = {0.25, 0.5, 1, 2, 4, 8, 16, 32};
  for (const auto& c : critical) {
    if (c.omega >= band.low && c.omega <= band.high) w.push_back(c.omega);
    for (double o : offsets)
      for (double s : {-1.0, 1.0}) {
        const double x = c.omega + s * o * c.width;
        if (x > band.low && x < band.high) w.push_back(x);
      }
  }
  std::sort(w.begin(), w.end());
  w.erase(std::unique(w.begin(), w.end()), w.end());
  return w;
}

}  // namespace detail

/// Extremum of f over the band. `sign` = +1 finds the maximum, −1 the minimum.
/// Every grid extremum within a factor 2 of the best grid value is refined by
/// golden section until its bracket is narrower than omega_tol · max(1, ω) rad/s.
/// f must be ≥ 0 (a norm or a ratio of norms).
template <typename F>
BandExtremum band_extremum(F&& f, const FrequencyBand& band, int sign, const std::vector<CriticalFrequency>& critical,
                           int uniform_points = 256, double omega_tol = 1e-10) {
  BandExtremum best;
  const auto grid = detail::band_grid(band, band.high > band.low ? uniform_points : 1, critical);
  std::vector<double> v(grid.size());
  for (std::size_t i = 0; i < grid.size(); ++i) v[i] = sign * f(grid[i]);
  best.evaluations = int(grid.size());
  for (double x : v)
    if (std::isinf(x) && x > 0 && sign > 0) {
      best.status = ExtremumStatus::Infinite;
      best.value = std::numeric_limits<double>::infinity();
      best.omega = grid[std::size_t(&x - v.data())];
      return best;
    }
  const std::size_t n = grid.size();
  const double top = *std::max_element(v.begin(), v.end());
  // Candidates: local maxima of sign·f on the grid, endpoints included.
  std::vector<std::size_t> cand;
  for (std::size_t i = 0; i < n; ++i) {
    const bool left = i == 0 || v[i] >= v[i - 1];
    const bool right = i + 1 == n || v[i] >= v[i + 1];
    const bool promising = sign > 0 ? v[i] >= 0.5 * top : -v[i] <= 2.0 * -top;
    if (left && right && promising) cand.push_back(i);
  }
  best.value = -std::numeric_limits<double>::infinity();
  for (std::size_t i : cand) {
    double a = grid[i == 0 ? 0 : i - 1], b = grid[i + 1 == n ? n - 1 : i + 1];
    // Golden section on [a, b] for the maximum of sign·f.
    constexpr double g = 0.6180339887498949;
    double x1 = b - g * (b - a), x2 = a + g * (b - a);
    double f1 = sign * f(x1), f2 = sign * f(x2);
    best.evaluations += 2;
    double xb = grid[i], fb = v[i];
    const double tol = std::max(omega_tol * std::max(1.0, std::abs(grid[i])), 1e-15);
    while (b - a > tol) {
      if (f1 >= f2) {
        b = x2;
        x2 = x1;
        f2 = f1;
        x1 = b - g * (b - a);
        f1 = sign * f(x1);
      } else {
        a = x1;
        x1 = x2;
        f1 = f2;
        x2 = a + g * (b - a);
        f2 = sign * f(x2);
      }
      ++best.evaluations;
    }
    if (f1 > fb) xb = x1, fb = f1;
    if (f2 > fb) xb = x2, fb = f2;
    if (fb > best.value) {
      best.value = fb;
      best.omega = xb;
      best.omega_accuracy = b - a;
      best.value_accuracy = std::max(std::abs(fb - f1), std::abs(fb - f2));
    }
  }
  best.value *= sign;
  return best;
}

}  // namespace sfd
