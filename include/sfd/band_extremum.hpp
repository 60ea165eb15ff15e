#pragma once
/// \file band_extremum.hpp
/// The maximum or minimum of a scalar function of frequency over a band,
/// localised: a grid refined near given critical frequencies (e.g. pole
/// angles), then a bracketing refinement (Brent) of every promising grid extremum.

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
  /// Proved by a level set (level_set.hpp): no frequency of the band lies beyond
  /// `value` by more than 1e-10 relative. False for a sweep alone.
  bool certified = false;
};

/// A pole or zero near the unit circle: its frequency [rad/s] and the half-width
/// [rad/s] of the resonance it causes, about (1 − |λ|)/T.
struct CriticalFrequency {
  double omega;
  double width;
};

namespace detail {

/// Grid over the band: `uniform` evenly spaced points, plus points at
/// omega ± width·{¼, ½, 1, 2, 4, 8, 16} around each critical frequency, as far
/// as they are finer than the uniform spacing (coarser ones add nothing).
inline std::vector<double> band_grid(const FrequencyBand& band, int uniform,
                                     const std::vector<CriticalFrequency>& critical) {
  std::vector<double> w;
  const int m = std::max(uniform, 2);
  const double spacing = (band.high - band.low) / (m - 1);
  w.reserve(std::size_t(m) + 15 * critical.size());
  for (int i = 0; i + 1 < m; ++i) w.push_back(band.low + spacing * i);
  w.push_back(band.high);  // exactly: low + spacing·(m − 1) can round past it
  static constexpr double offsets[] = {0.25, 0.5, 1, 2, 4, 8, 16};
  for (const auto& c : critical) {
    if (c.width >= spacing) continue;  // the uniform grid resolves this resonance
    if (c.omega >= band.low && c.omega <= band.high) w.push_back(c.omega);
    for (double o : offsets) {
      if (o * c.width > spacing) break;
      for (double s : {-1.0, 1.0}) {
        const double x = c.omega + s * o * c.width;
        if (x > band.low && x < band.high) w.push_back(x);
      }
    }
  }
  std::sort(w.begin(), w.end());
  w.erase(std::unique(w.begin(), w.end()), w.end());
  return w;
}

/// Uniform points for a band: 65 across [0, π/T], fewer for a narrower band,
/// never fewer than 16.
inline int uniform_points(const FrequencyBand& band, double sample_time) {
  const double share = (band.high - band.low) / (pi / sample_time);
  return std::max(16, int(std::ceil(64 * share)) + 1);
}

struct BrentResult {
  double x, value, bracket, value_spread;
  int evaluations;
};

/// Brent's method (golden section with parabolic steps) for the maximum of g
/// on [a, b], started at x0 with g(x0) = g0 known; stops when the bracket is
/// below about 4·tol. value_spread is the largest |g(x) − g| over the last
/// points kept, an estimate of how flat g is across the final bracket.
template <typename G>
BrentResult brent_maximise(G&& g, double a, double b, double x0, double g0, double tol) {
  constexpr double c = 0.3819660112501051;  // (3 − √5)/2
  double x = x0, w = x0, v = x0, fx = -g0, fw = fx, fv = fx;  // minimise −g
  double d = 0, e = 0;
  int evals = 0;
  for (int iter = 0; iter < 200; ++iter) {
    const double m = 0.5 * (a + b);
    const double tol1 = tol + 1e-15, tol2 = 2 * tol1;
    if (std::abs(x - m) <= tol2 - 0.5 * (b - a)) break;
    bool golden = true;
    if (std::abs(e) > tol1) {
      double r = (x - w) * (fx - fv), q = (x - v) * (fx - fw), p = (x - v) * q - (x - w) * r;
      q = 2 * (q - r);
      if (q > 0) p = -p;
      q = std::abs(q);
      const double e_old = e;
      e = d;
      if (std::abs(p) < std::abs(0.5 * q * e_old) && p > q * (a - x) && p < q * (b - x)) {
        d = p / q;  // parabolic step
        const double u = x + d;
        if (u - a < tol2 || b - u < tol2) d = x < m ? tol1 : -tol1;
        golden = false;
      }
    }
    if (golden) {
      e = (x < m ? b : a) - x;
      d = c * e;
    }
    const double u = x + (std::abs(d) >= tol1 ? d : (d > 0 ? tol1 : -tol1));
    const double fu = -g(u);
    ++evals;
    if (fu <= fx) {
      (u < x ? b : a) = x;
      v = w, fv = fw, w = x, fw = fx, x = u, fx = fu;
    } else {
      (u < x ? a : b) = u;
      if (fu <= fw || w == x) {
        v = w, fv = fw, w = u, fw = fu;
      } else if (fu <= fv || v == x || v == w) {
        v = u, fv = fu;
      }
    }
  }
  return {x, -fx, b - a, std::max(std::abs(fx - fw), std::abs(fx - fv)), evals};
}

}  // namespace detail

/// Extremum of f over the band. `sign` = +1 finds the maximum, −1 the minimum.
/// Every grid extremum within a factor 2 of the best grid value is refined by
/// Brent's method until its bracket is narrower than about omega_tol · max(1, ω) rad/s.
/// f must be ≥ 0 (a norm or a ratio of norms).
template <typename F>
BandExtremum band_extremum(F&& f, const FrequencyBand& band, int sign, const std::vector<CriticalFrequency>& critical,
                           int uniform_points, double omega_tol = 1e-10) {
  BandExtremum best;
  const auto grid = detail::band_grid(band, band.high > band.low ? uniform_points : 1, critical);
  // (a one-point band degenerates to that point, twice)
  std::vector<double> v(grid.size());
  for (std::size_t i = 0; i < grid.size(); ++i) v[i] = sign * f(grid[i]);
  best.evaluations = int(grid.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    if (std::isinf(v[i]) && v[i] > 0 && sign > 0) {
      best.status = ExtremumStatus::Infinite;
      best.value = std::numeric_limits<double>::infinity();
      best.omega = grid[i];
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
    const double a = grid[i == 0 ? 0 : i - 1], b = grid[i + 1 == n ? n - 1 : i + 1];
    const auto r = detail::brent_maximise([&](double w) { return sign * f(w); }, a, b, grid[i], v[i],
                                          omega_tol * std::max(1.0, std::abs(grid[i])));
    best.evaluations += r.evaluations;
    if (r.value > best.value) {
      best.value = r.value;
      best.omega = r.x;
      best.omega_accuracy = r.bracket;
      best.value_accuracy = r.value_spread;
    }
  }
  best.value *= sign;
  return best;
}

/// H∞,F, H−,F and J = H∞,F / H−,F of one design.
struct PerformanceIndex {
  BandExtremum hinf;
  BandExtremum hminus;
  double J = 0;
};

}  // namespace sfd
