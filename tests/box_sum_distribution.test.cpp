#include "sfd/box_sum_distribution.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "sfd/noise.hpp"

using sfd::BoxSumDistribution;

namespace {

/// P(U_a + U_c ≤ x) for U_a, U_c uniform on [−a, a], [−c, c], a ≥ c: the trapezoid, in closed form.
double trapezoid_cdf(double x, double a, double c) {
  if (x <= -a - c) return 0;
  if (x <= -a + c) return (x + a + c) * (x + a + c) / (8 * a * c);
  if (x <= a - c) return (x + a) / (2 * a);
  if (x <= a + c) return 1 - (a + c - x) * (a + c - x) / (8 * a * c);
  return 1;
}

}  // namespace

TEST_CASE("box sum: one box is the uniform CDF, two are the trapezoid", "[noise]") {
  BoxSumDistribution d;
  std::vector<double> one{-0.3};  // the sign does not matter
  d.build(one);
  for (int i = 0; i <= 1000; ++i) {
    const double x = -0.4 + 0.8 * i / 1000.0;
    CHECK(d.cdf(x) == Approx(std::clamp((x + 0.3) / 0.6, 0.0, 1.0)).margin(1e-14));
  }
  CHECK(d.variance() == Approx(0.09 / 3).epsilon(1e-15));

  const double a = 1.0, c = 0.3;
  std::vector<double> two{c, a};  // any order
  d.build(two);
  // Linear interpolation between grid points of spacing h errs by at most
  // h²/8 max|F''| = h²/8 · 1/(4ac) on the ramps.
  const double h = 2 * (a + c) / double(BoxSumDistribution::grid_points - 1);
  const double bound = h * h / 8 / (4 * a * c);
  double worst = 0;
  for (int i = 0; i <= 4000; ++i) {
    const double x = -1.5 + 3.0 * i / 4000.0;
    worst = std::max(worst, std::abs(d.cdf(x) - trapezoid_cdf(x, a, c)));
  }
  CHECK(worst <= 1.01 * bound);
  CHECK(d.variance() == Approx((a * a + c * c) / 3).epsilon(1e-15));
}

TEST_CASE("box sum: a filter's many terms against two million draws", "[noise]") {
  // Impulse responses as the observer's noise filter gives them: h_0 = 1, then
  // an oscillating decay, and a slow one whose many small terms are lumped.
  for (int shape : {0, 1}) {
    CAPTURE(shape);
    std::vector<double> b;
    for (int j = 0; j < 150; ++j)
      b.push_back(0.01 * (j == 0 ? 1.0 : shape == 0 ? -0.7 * std::pow(0.8, j) * std::cos(0.7 * j)
                                                    : 0.15 * std::pow(0.97, j)));
    const std::vector<double> terms = b;
    BoxSumDistribution d;
    d.build(b);
    double variance = 0;
    for (double t : terms) variance += t * t / 3;
    CHECK(d.variance() == Approx(variance).epsilon(1e-12));

    const int draws = 2000000;
    sfd::UniformNoise noise(42 + std::uint64_t(shape));
    std::vector<double> sum(draws);
    for (double& s : sum) {
      s = 0;
      for (double t : terms) s += t * noise(-1, 1);
    }
    std::sort(sum.begin(), sum.end());
    const double sd = std::sqrt(variance);
    for (int i = -30; i <= 30; ++i) {
      const double x = sd * i / 10.0;
      const double empirical = double(std::upper_bound(sum.begin(), sum.end(), x) - sum.begin()) / draws;
      const double F = d.cdf(x);
      const double se = std::sqrt(std::max(F * (1 - F), 1e-6) / draws);
      CAPTURE(x, F, empirical);
      // 4 standard errors, plus 3e-4 for the grid and for lumping the narrow
      // terms (a rate error of 0.03 points at most). A grid of 257 points
      // errs by 2.5e-3 here, from interpolating after each of the convolutions.
      CHECK(std::abs(F - empirical) <= 4 * se + 3e-4);
    }
  }
}

TEST_CASE("box sum: no noise is a step at zero, a non-finite sum is an error", "[noise]") {
  BoxSumDistribution d;
  std::vector<double> none;
  d.build(none);
  CHECK(d.cdf(-1e-300) == 0.0);
  CHECK(d.cdf(0) == 1.0);
  std::vector<double> zeros{0.0, 0.0};
  d.build(zeros);
  CHECK(d.cdf(-1e-12) == 0.0);
  CHECK(d.cdf(1e-12) == 1.0);
  CHECK(d.variance() == 0.0);
  // The impulse response of an unstable filter overflows: an error, not NaN.
  std::vector<double> growing;
  for (int j = 0; j < 2000; ++j) growing.push_back(std::pow(1.5, j));
  CHECK_THROWS_WITH(d.build(growing), Catch::StartsWith("noise: the sum of the scaled uniform terms is not finite"));
}
