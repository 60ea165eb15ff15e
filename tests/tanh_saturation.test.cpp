#include "sfd/tanh_saturation.hpp"

#include <cmath>
#include <random>

#include <catch2/catch.hpp>

#include "test_support.hpp"

namespace {
/// tanh from exponentials in long double: an implementation independent of std::tanh.
long double tanh_by_exp(long double t) {
  const long double e = std::exp(-2 * std::fabs(t));
  return std::copysign((1 - e) / (1 + e), t);
}
}  // namespace

TEST_CASE("tanh saturation: the closed form, its slope at 0 and its asymptotes", "[nonlinearity][tanh_saturation]") {
  const sfd::TanhSaturationParams<double> p{-0.4, 0.6, 0.9};
  sfd::TanhSaturation<double> sat(p);
  std::mt19937_64 rng(5);
  const sfd::test::Uniform u{-3, 3};
  double previous_x = -10, previous_v = sat.step(-10).v;
  std::vector<double> xs;
  for (int i = 0; i < 2000; ++i) xs.push_back(u(rng));
  std::sort(xs.begin(), xs.end());
  for (double x : xs) {
    const auto o = sat.step(x);
    const long double L = x >= 0 ? 0.6L : 0.4L;
    CHECK(o.v == Approx(double(L * tanh_by_exp(0.9L * x / L))).epsilon(1e-15).margin(1e-300));
    CHECK(o.branch == 0);
    CHECK(o.v > -0.4);
    CHECK(o.v < 0.6);
    CHECK(o.v >= previous_v);  // increasing
    CHECK(x >= previous_x);
    previous_x = x, previous_v = o.v;
  }
  // Slope `slope` at 0 from either side; continuous there with zero curvature jump to first order.
  const double h = 1e-7;
  CHECK((sat.step(h).v - sat.step(0).v) / h == Approx(0.9).epsilon(1e-6));
  CHECK((sat.step(0).v - sat.step(-h).v) / h == Approx(0.9).epsilon(1e-6));
  CHECK(sat.step(50).v == Approx(0.6).epsilon(1e-15));
  CHECK(sat.step(-50).v == Approx(-0.4).epsilon(1e-15));
  CHECK(p.suggested_mu_l() == 0.9);
  // Single precision follows double to float rounding.
  sfd::TanhSaturation<float> f(sfd::TanhSaturationParams<float>{-0.4f, 0.6f, 0.9f});
  for (double x : {-2.0, -0.3, 0.01, 0.4, 2.5}) CHECK(double(f.step(float(x)).v) == Approx(sat.step(x).v).epsilon(1e-6));
}

TEST_CASE("tanh saturation: bad parameters are refused, naming the field", "[nonlinearity][tanh_saturation]") {
  using P = sfd::TanhSaturationParams<double>;
  CHECK_THROWS_WITH(sfd::TanhSaturation<double>(P{-1, 0, 1}), "tanh_saturation.upper: must be > 0, got 0");
  CHECK_THROWS_WITH(sfd::TanhSaturation<double>(P{0.1, 1, 1}), "tanh_saturation.lower: must be < 0, got 0.1");
  CHECK_THROWS_WITH(sfd::TanhSaturation<double>(P{-1, 1, 0}), "tanh_saturation.slope: must be > 0, got 0");
}
