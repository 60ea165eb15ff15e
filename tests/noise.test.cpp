#include "sfd/noise.hpp"

#include <catch2/catch.hpp>

TEST_CASE("noise: the bit mapping is fixed, so draws are the same on every platform", "[noise]") {
  // The C++ standard fixes mt19937_64's 10000th output for the default seed.
  std::mt19937_64 ref;
  ref.discard(9999);
  CHECK(ref() == 9981545732273789042ull);
  sfd::UniformNoise n(std::mt19937_64::default_seed);
  for (int i = 0; i < 9999; ++i) n.unit();
  CHECK(n.unit() == double(9981545732273789042ull >> 11) * 0x1.0p-53);
}

TEST_CASE("noise: uniform between low and high with the right moments", "[noise]") {
  sfd::UniformNoise n(12345);
  const int N = 200000;
  double sum = 0, sum2 = 0, lo = 1, hi = -1;
  for (int i = 0; i < N; ++i) {
    const double x = n(-0.01, 0.01);
    sum += x;
    sum2 += x * x;
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
  CHECK(lo >= -0.01);
  CHECK(hi < 0.01);
  CHECK(sum / N == Approx(0.0).margin(1e-4));                  // σ/√N ≈ 1.3e-5
  CHECK(sum2 / N == Approx(0.02 * 0.02 / 12).epsilon(0.01));  // variance (b − a)²/12
}

TEST_CASE("noise: equal seeds give equal streams, different seeds differ", "[noise]") {
  sfd::UniformNoise a(7), b(7), c(8);
  int differ = 0;
  for (int i = 0; i < 100; ++i) {
    const double x = a.unit();
    CHECK(x == b.unit());
    differ += x != c.unit();
  }
  CHECK(differ == 100);
}
