#include "sfd/backlash.hpp"

#include <algorithm>
#include <random>

#include <catch2/catch.hpp>

#include "test_support.hpp"

using sfd::Backlash;
using sfd::BacklashParams;
using sfd::BacklashZone;

TEST_CASE("backlash: every zone entered and left, by hand", "[backlash]") {
  // m1 = 2, m2 = 0.5, D1 = 0.1, D2 = 0.3 (asymmetric), v0 = 0.
  Backlash<double> b(BacklashParams<double>{2.0, 0.5, 0.1, 0.3, 0.0});
  // k = 0: x(-1) = x(0), so Δx = 0: memory, v = v0.
  auto o = b.step(0.05);
  CHECK(o.zone == BacklashZone::Memory);
  CHECK(o.v == 0.0);
  // Up, but inside the gap: x = 0.08 < v/m1 + D1 = 0.1.
  o = b.step(0.08);
  CHECK(o.zone == BacklashZone::Memory);
  CHECK(o.v == 0.0);
  // Up past the gap: v = m1 (x − D1) = 2 (0.3 − 0.1) = 0.4.
  o = b.step(0.3);
  CHECK(o.zone == BacklashZone::DrivingUp);
  CHECK(o.v == Approx(0.4).epsilon(1e-15));
  CHECK(o.mu == 2.0);
  CHECK(o.phi == Approx(-0.2).epsilon(1e-15));
  // Turn around: falling, threshold v/m2 − D2 = 0.8 − 0.3 = 0.5 > 0.29, so drive down at once
  // (with m2 < m1 the down line lies above the up line here): v = m2 (x + D2) = 0.295.
  o = b.step(0.29);
  CHECK(o.zone == BacklashZone::DrivingDown);
  CHECK(o.v == Approx(0.295).epsilon(1e-15));
  CHECK(o.mu == 0.5);
  CHECK(o.phi == Approx(0.15).epsilon(1e-15));
  // Rising again: threshold v/m1 + D1 = 0.2475 < 0.295, so drive up: v = 2 (0.295 − 0.1) = 0.39.
  o = b.step(0.295);
  CHECK(o.zone == BacklashZone::DrivingUp);
  CHECK(o.v == Approx(0.39).epsilon(1e-15));
  // Stand still: memory holds v.
  o = b.step(0.295);
  CHECK(o.zone == BacklashZone::Memory);
  CHECK(o.v == Approx(0.39).epsilon(1e-15));
  CHECK(o.mu == 0.0);
  CHECK(o.phi == o.v);
  // Unit slopes: memory while rising and while falling inside the gap, and both exits.
  Backlash<double> c(BacklashParams<double>{1.0, 1.0, 0.1, 0.2, 0.0});
  c.step(0.0);
  o = c.step(0.05);  // 0.05 < 0 + 0.1: memory while rising
  CHECK(o.zone == BacklashZone::Memory);
  o = c.step(-0.15);  // −0.15 > 0 − 0.2: memory while falling
  CHECK(o.zone == BacklashZone::Memory);
  o = c.step(-0.25);  // below −0.2: driving down, v = −0.25 + 0.2 = −0.05
  CHECK(o.zone == BacklashZone::DrivingDown);
  CHECK(o.v == Approx(-0.05).epsilon(1e-14));
  o = c.step(-0.1);  // rising, −0.1 < −0.05 + 0.1: memory
  CHECK(o.zone == BacklashZone::Memory);
  CHECK(o.v == Approx(-0.05).epsilon(1e-14));
  o = c.step(0.2);  // rising past −0.05 + 0.1: v = 0.2 − 0.1
  CHECK(o.zone == BacklashZone::DrivingUp);
  CHECK(o.v == Approx(0.1).epsilon(1e-14));
}

TEST_CASE("backlash: v = mu x + phi in every zone", "[backlash]") {
  std::mt19937_64 rng(7);
  const sfd::test::Uniform step{-0.2, 0.2};
  Backlash<double> b(BacklashParams<double>{0.7, 1.3, 0.05, 0.12, 0.01});
  double x = 0;
  int seen[4] = {0, 0, 0, 0};
  for (int k = 0; k < 5000; ++k) {
    x += step(rng);
    const auto o = b.step(x);
    ++seen[int(o.zone)];
    CHECK(o.v == Approx(o.mu * x + o.phi).margin(1e-12));
  }
  CHECK(seen[1] > 100);
  CHECK(seen[2] > 100);
  CHECK(seen[3] > 100);
}

TEST_CASE("backlash: equals the play operator for m1 = m2 (1000 random sequences)", "[backlash]") {
  for (std::uint64_t seed = 1; seed <= 1000; ++seed) {
    CAPTURE(seed);
    std::mt19937_64 rng(seed);
    const sfd::test::Uniform unit{0.0, 1.0};
    const double m = 0.2 + 2 * unit(rng), D1 = 0.3 * unit(rng), D2 = 0.3 * unit(rng);
    std::vector<double> xs(200);
    double x = unit(rng) - 0.5;
    for (auto& xi : xs) xi = (x += 0.3 * (unit(rng) - 0.5));
    // v0 inside the band of x(0): m (x0 − D1) ≤ v0 ≤ m (x0 + D2).
    const double v0 = m * (xs[0] - D1) + unit(rng) * m * (D1 + D2);
    Backlash<double> b(BacklashParams<double>{m, m, D1, D2, v0});
    double v = v0;
    for (std::size_t k = 0; k < xs.size(); ++k) {
      v = std::min(std::max(v, m * (xs[k] - D1)), m * (xs[k] + D2));
      const double got = b.step(xs[k]).v;
      REQUIRE(got == Approx(v).margin(1e-12));
    }
  }
}

TEST_CASE("backlash: reset restores the initial memory", "[backlash]") {
  Backlash<double> b(BacklashParams<double>{1, 1, 0.1, 0.1, 0.5});
  b.step(0.0);
  b.step(2.0);
  b.reset();
  const auto o = b.step(3.0);  // first step after reset: Δx = 0, v = v0
  CHECK(o.zone == BacklashZone::Memory);
  CHECK(o.v == 0.5);
}

TEST_CASE("backlash: bad parameters are rejected with the field named", "[backlash][errors]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(Backlash<double>(BacklashParams<double>{0.0, 1, 0, 0, 0}), "backlash.m1: must be > 0, got 0");
  CHECK_THROWS_WITH(Backlash<double>(BacklashParams<double>{1, -2, 0, 0, 0}), "backlash.m2: must be > 0, got -2");
  CHECK_THROWS_WITH(Backlash<double>(BacklashParams<double>{1, 1, -0.1, 0, 0}), "backlash.D1: must be >= 0, got -0.1");
  CHECK_THROWS_WITH(Backlash<double>(BacklashParams<double>{1, 1, 0, -1, 0}), "backlash.D2: must be >= 0, got -1");
  CHECK_THROWS_WITH(Backlash<double>(BacklashParams<double>{1, 1, 0, 0, nan}), Catch::StartsWith("backlash.v0: must be finite"));
  CHECK_THROWS_AS(Backlash<double>(BacklashParams<double>{1, 1, 0, 0, nan}), sfd::Error);
}

TEST_CASE("backlash: float instantiation", "[backlash]") {
  Backlash<float> b(BacklashParams<float>{0.8f, 0.8f, 0.05f, 0.05f, 0.0f});
  b.step(0.0f);
  const auto o = b.step(1.0f);
  CHECK(o.zone == BacklashZone::DrivingUp);
  CHECK(o.v == Approx(0.8f * 0.95f));
}
