#include "sfd/saturation.hpp"

#include <algorithm>
#include <random>

#include <catch2/catch.hpp>

#include "test_support.hpp"

TEMPLATE_TEST_CASE("saturation: clamp(slope·x, lower, upper), on random inputs", "[nonlinearity][saturation]", float,
                   double) {
  using S = TestType;
  const sfd::SaturationParams<S> p{S(-0.3), S(0.5), S(0.8)};
  sfd::Saturation<S> sat(p);
  std::mt19937_64 rng(4);
  const sfd::test::Uniform u{-1.5, 1.5};
  int seen[4] = {0, 0, 0, 0};
  for (int i = 0; i < 2000; ++i) {
    const S x = S(u(rng));
    const auto o = sat.step(x);
    ++seen[o.branch];
    CHECK(o.v == std::clamp(S(0.8) * x, S(-0.3), S(0.5)));
    CHECK(o.branch == (S(0.8) * x > S(0.5) ? 1 : S(0.8) * x < S(-0.3) ? 3 : 2));
    CHECK(o.v <= S(0.5));
    CHECK(o.v >= S(-0.3));
  }
  CHECK(seen[1] > 100);
  CHECK(seen[2] > 100);
  CHECK(seen[3] > 100);
  CHECK(p.suggested_mu_l() == S(0.8));
}

TEST_CASE("saturation: bad parameters are refused, naming the field", "[nonlinearity][saturation]") {
  using P = sfd::SaturationParams<double>;
  CHECK_THROWS_WITH(sfd::Saturation<double>(P{1, 1, 1}), "saturation.upper: must be > lower, got 1");
  CHECK_THROWS_WITH(sfd::Saturation<double>(P{-1, 1, -2}), "saturation.slope: must be > 0, got -2");
  CHECK_THROWS_WITH(sfd::Saturation<double>(P{-1, INFINITY, 1}), "saturation.upper: must be finite, got inf");
}
