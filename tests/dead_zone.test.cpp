#include "sfd/dead_zone.hpp"

#include <random>

#include <catch2/catch.hpp>

#include "test_support.hpp"

TEMPLATE_TEST_CASE("dead zone: the three pieces of its definition, on random inputs", "[nonlinearity][dead_zone]",
                   float, double) {
  using S = TestType;
  const sfd::DeadZoneParams<S> p{S(0.2), S(0.05), S(1.5), S(0.7)};
  sfd::DeadZone<S> dz(p);
  std::mt19937_64 rng(3);
  const sfd::test::Uniform u{-1, 1};
  int seen[4] = {0, 0, 0, 0};
  for (int i = 0; i < 2000; ++i) {
    const S x = S(u(rng));
    const auto o = dz.step(x);
    ++seen[o.branch];
    if (x > S(0.2)) {
      CHECK(o.branch == 1);
      CHECK(o.v == S(1.5) * (x - S(0.2)));
      CHECK(o.v > 0);
    } else if (x < S(-0.05)) {
      CHECK(o.branch == 3);
      CHECK(o.v == S(0.7) * (x + S(0.05)));
      CHECK(o.v < 0);
    } else {
      CHECK(o.branch == 2);
      CHECK(o.v == 0);
    }
  }
  CHECK(seen[1] > 100);
  CHECK(seen[2] > 100);
  CHECK(seen[3] > 100);
  // Continuous at both edges, and no memory: the same x gives the same v after any history.
  CHECK(dz.step(S(0.2)).v == 0);
  CHECK(dz.step(S(-0.05)).v == 0);
  CHECK(dz.step(S(0.5)).v == dz.step(S(0.5)).v);
  CHECK(p.suggested_mu_l() == (S(1.5) + S(0.7)) / 2);
}

TEST_CASE("dead zone: bad parameters are refused, naming the field", "[nonlinearity][dead_zone]") {
  using P = sfd::DeadZoneParams<double>;
  CHECK_THROWS_WITH(sfd::DeadZone<double>(P{-0.1, 0, 1, 1}), "dead_zone.right: must be >= 0, got -0.1");
  CHECK_THROWS_WITH(sfd::DeadZone<double>(P{0, -1, 1, 1}), "dead_zone.left: must be >= 0, got -1");
  CHECK_THROWS_WITH(sfd::DeadZone<double>(P{0, 0, 0, 1}), "dead_zone.m_right: must be > 0, got 0");
  CHECK_THROWS_WITH(sfd::DeadZone<double>(P{0, 0, 1, std::nan("")}), "dead_zone.m_left: must be finite, got nan");
  CHECK_FALSE(P{0.1, 0.1, 1, 1}.check());
}
