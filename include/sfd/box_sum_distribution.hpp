#pragma once
/// \file box_sum_distribution.hpp
/// The distribution of n = Σ_i b_i U_i with U_i independent and uniform on
/// [−1, 1]: what a linear residual filter with impulse response h makes of
/// uniform output noise of half-width a (b_i = a |h_i|). The detection-oriented
/// design uses it to average the alarm rates over the noise exactly instead of
/// over a few noise seeds.
///
/// The CDF is kept on a grid over the support [−S, S]. The two widest terms
/// start it in closed form; the next widest are convolved in one by one, each
/// exactly for a piecewise-linear CDF:
///   F ← (G(x + b) − G(x − b)) / 2b,  G = ∫F,
/// and the many narrow ones of a slowly decaying filter go in together as k
/// equal boxes with their variance and fourth cumulant, k = (Σb²)²/Σb⁴ (their
/// effective number; a near-normal shape for large k, by the central limit).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <functional>
#include <vector>

#include "error.hpp"

namespace sfd {

class BoxSumDistribution {
 public:
  static constexpr std::size_t grid_points = 513;
  static constexpr std::size_t exact_terms = 12;  ///< widest terms convolved one by one
  static constexpr int max_lumped_boxes = 8;      ///< boxes that stand for all narrower terms

  /// Builds the distribution of Σ b_i U_i (the signs of b_i do not matter).
  /// `halfwidths` is reordered. Allocates only when it needs more room than
  /// before. Throws sfd::Error if the sum is not finite (e.g. the terms of an
  /// unstable filter's impulse response).
  void build(std::vector<double>& halfwidths) {
    for (double& b : halfwidths) {
      b = std::abs(b);
      if (!std::isfinite(b)) not_finite();  // before sorting: NaN has no order
    }
    const std::size_t exact = std::min(exact_terms, halfwidths.size());
    std::partial_sort(halfwidths.begin(), halfwidths.begin() + std::ptrdiff_t(exact), halfwidths.end(),
                      std::greater<double>());
    double support = 0, rest_squares = 0, rest_fourths = 0;
    variance_ = 0;
    for (std::size_t i = 0; i < halfwidths.size(); ++i) {
      const double b2 = halfwidths[i] * halfwidths[i];
      variance_ += b2 / 3;
      if (i < exact) {
        support += halfwidths[i];
      } else {
        rest_squares += b2;
        rest_fourths += b2 * b2;
      }
    }
    // k boxes of half-width w = sqrt(Σb²/k): the same variance, and for this k the same fourth cumulant.
    const int lumped = rest_squares > 0
        ? std::clamp(int(std::lround(rest_squares * rest_squares / rest_fourths)), 1, max_lumped_boxes) : 0;
    const double lumped_box = lumped > 0 ? std::sqrt(rest_squares / lumped) : 0.0;
    support += lumped * lumped_box;
    if (!std::isfinite(support) || !std::isfinite(variance_)) not_finite();
    if (!(support > 0)) {  // no noise: a step at 0
      low_ = 0;
      step_ = 0;
      return;
    }
    low_ = -support;
    step_ = 2 * support / double(grid_points - 1);
    cdf_.resize(grid_points);
    integral_.resize(grid_points);
    next_.resize(grid_points);
    // The two widest in closed form (a trapezoid density: its CDF is smooth
    // enough for the grid), the others convolved in.
    const double b0 = halfwidths[0], b1 = exact > 1 ? halfwidths[1] : 0.0;
    for (std::size_t i = 0; i < grid_points; ++i)
      cdf_[i] = b1 > 0 ? std::clamp((box_integral(x(i) + b1, b0) - box_integral(x(i) - b1, b0)) / (2 * b1), 0.0, 1.0)
                       : std::clamp((x(i) + b0) / (2 * b0), 0.0, 1.0);
    for (std::size_t t = 2; t < exact; ++t) convolve_box(halfwidths[t]);
    for (int t = 0; t < lumped; ++t) convolve_box(lumped_box);
    slope_.resize(grid_points);
    slope_[0] = (cdf_[1] - cdf_[0]) / step_;
    slope_[grid_points - 1] = (cdf_[grid_points - 1] - cdf_[grid_points - 2]) / step_;
    for (std::size_t i = 1; i + 1 < grid_points; ++i) slope_[i] = (cdf_[i + 1] - cdf_[i - 1]) / (2 * step_);
  }

  /// P(n ≤ value): the grid's values joined by cubic Hermite pieces with the
  /// grid's central slopes, so that the CDF and its density are continuous
  /// (a gradient search sees no kinks between grid points); exact where the
  /// CDF is linear.
  double cdf(double value) const {
    if (step_ == 0) return value >= 0 ? 1.0 : 0.0;
    const double at = (value - low_) / step_;
    if (at <= 0) return 0;
    if (at >= double(grid_points - 1)) return 1;
    const auto i = std::size_t(at);
    return std::clamp(hermite(i, at - double(i)), 0.0, 1.0);
  }

  /// The density at `value`: the derivative of cdf() (0 for no noise).
  double density(double value) const {
    if (step_ == 0) return 0;
    const double at = (value - low_) / step_;
    if (at <= 0 || at >= double(grid_points - 1)) return 0;
    const auto i = std::size_t(at);
    const double t = at - double(i), t2 = t * t;
    const double F = hermite(i, t);
    if (F <= 0 || F >= 1) return 0;  // where cdf() is clamped
    return ((6 * t2 - 6 * t) * (cdf_[i] - cdf_[i + 1])) / step_ + (3 * t2 - 4 * t + 1) * slope_[i] +
           (3 * t2 - 2 * t) * slope_[i + 1];
  }

  /// S: the noise lies in [−S, S].
  double support() const { return -low_; }

  double variance() const { return variance_; }

 private:
  double x(std::size_t i) const { return low_ + step_ * double(i); }

  /// The CDF's cubic piece in grid cell i at fraction t of it.
  double hermite(std::size_t i, double t) const {
    const double t2 = t * t, t3 = t2 * t;
    return (2 * t3 - 3 * t2 + 1) * cdf_[i] + (t3 - 2 * t2 + t) * step_ * slope_[i] + (3 * t2 - 2 * t3) * cdf_[i + 1] +
           (t3 - t2) * step_ * slope_[i + 1];
  }

  [[noreturn]] static void not_finite() {
    detail::raise("noise", "the sum of the scaled uniform terms is not finite (from an unstable residual filter?)");
  }

  /// ∫ from −∞ to t of the CDF of one box on [−b, b].
  static double box_integral(double t, double b) {
    if (t <= -b) return 0;
    if (t >= b) return t;
    return (t + b) * (t + b) / (4 * b);
  }

  /// F ← (G(x + b) − G(x − b)) / 2b at every grid point. x(i) ± b falls at the
  /// same offset within a grid cell for every i, so G there is a fixed
  /// combination of G, F at one grid point (G exact for the piecewise-linear F).
  void convolve_box(double b) {
    if (!(b > 1e-6 * step_)) return;  // negligible, and the difference would be all rounding
    const auto n = std::ptrdiff_t(grid_points);
    integral_[0] = 0;
    for (std::ptrdiff_t i = 1; i < n; ++i) integral_[i] = integral_[i - 1] + step_ * (cdf_[i - 1] + cdf_[i]) / 2;
    const double shift = b / step_;
    const auto q = std::ptrdiff_t(shift);
    const double up = (shift - double(q)) * step_, down = step_ - up;  // x(i) + b = x(i + q) + up, x(i) − b = x(i − q − 1) + down
    // ∫F up to x(j) + s, 0 ≤ s ≤ step: 0 left of the grid, F = 1 right of it.
    auto G = [&](std::ptrdiff_t j, double s) {
      if (j < 0) return 0.0;
      if (j >= n - 1) return integral_[n - 1] + double(j - (n - 1)) * step_ + s;
      return integral_[j] + s * cdf_[j] + s * s * (cdf_[j + 1] - cdf_[j]) / (2 * step_);
    };
    for (std::ptrdiff_t i = 0; i < n; ++i)
      next_[i] = std::clamp((G(i + q, up) - G(i - q - 1, down)) / (2 * b), 0.0, 1.0);
    cdf_.swap(next_);
  }

  double low_ = 0, step_ = 0, variance_ = 0;
  std::vector<double> cdf_, slope_, integral_, next_;
};

}  // namespace sfd
