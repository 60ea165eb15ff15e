#include "sfd/prandtl_ishlinskii.hpp"

#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "sfd/backlash.hpp"
#include "test_support.hpp"

namespace {

/// The play operator of half-width r written from its definition as a rate-independent
/// stop: the output follows x only once |x − z| would exceed r, otherwise it holds.
struct SlowPlay {
  double r, z;
  double step(double x) {
    if (z < x - r) z = x - r;       // pushed up by the input
    else if (z > x + r) z = x + r;  // pushed down
    return z;
  }
};

/// A slowly wandering input with turns at many amplitudes.
std::vector<double> wandering(std::uint64_t seed, int n) {
  std::mt19937_64 rng(seed);
  const sfd::test::Uniform u{-1, 1};
  std::vector<double> x(n);
  double level = 0, speed = 0;
  for (int k = 0; k < n; ++k) {
    speed = 0.9 * speed + 0.02 * u(rng);
    level += speed;
    x[k] = level + 0.01 * u(rng);
  }
  return x;
}

}  // namespace

TEST_CASE("Prandtl–Ishlinskii: equal to p0·x plus a weighted sum of plays from their definition",
          "[nonlinearity][prandtl_ishlinskii]") {
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    CAPTURE(seed);
    std::mt19937_64 rng(seed);
    const int plays = 1 + int(rng() % 6);
    sfd::PrandtlIshlinskiiParams<double> p;
    p.p0 = sfd::test::Uniform{0, 0.5}(rng);
    p.radii = (sfd::test::random_matrix(rng, plays, 1, 0.2).array() + 0.2).matrix();
    p.weights = (sfd::test::random_matrix(rng, plays, 1, 0.4).array() + 0.5).matrix();
    p.initial = sfd::test::random_matrix(rng, plays, 1, 0.1);
    sfd::PrandtlIshlinskii<double> pi(p);
    std::vector<SlowPlay> slow;
    for (int i = 0; i < plays; ++i) slow.push_back({p.radii(i), p.initial(i)});
    int moved_total = 0;
    for (int pass = 0; pass < 2; ++pass) {  // reset() starts over
      for (double x : wandering(seed, 3000)) {
        double v = p.p0 * x;
        int moved = 0;
        for (auto& s : slow) {
          const double before = s.z;
          s.step(x);
          moved += s.z != before;
        }
        for (int i = 0; i < plays; ++i) v += p.weights(i) * slow[i].z;
        const auto o = pi.step(x);
        CHECK(o.v == Approx(v).epsilon(1e-14).margin(1e-14));
        CHECK(o.branch == moved);
        moved_total += moved;
      }
      pi.reset();
      for (int i = 0; i < plays; ++i) slow[i].z = p.initial(i);
    }
    CHECK(moved_total > 0);
  }
}

TEST_CASE("Prandtl–Ishlinskii: one play is the symmetric backlash, and zero radii are linear",
          "[nonlinearity][prandtl_ishlinskii]") {
  const double m = 0.8, D = 0.05;
  sfd::PrandtlIshlinskiiParams<double, 1> one;
  one.radii << D;
  one.weights << m;
  one.initial << 0.0;
  sfd::PrandtlIshlinskii<double, 1> play(one);
  sfd::Backlash<double> backlash(sfd::BacklashParams<double>{m, m, D, D, 0.0});
  const auto x = wandering(7, 4000);
  REQUIRE(std::abs(x[0]) <= D);  // the backlash starts in memory; the play must start inside its gap too
  double worst = 0;
  for (double xk : x) worst = std::max(worst, std::abs(play.step(xk).v - backlash.step(xk).v));
  CHECK(worst <= 1e-15);

  sfd::PrandtlIshlinskiiParams<double> linear;
  linear.p0 = 0.3;
  linear.radii = Eigen::Vector2d(0, 0);
  linear.weights = Eigen::Vector2d(0.2, 0.4);
  linear.initial = Eigen::Vector2d(0.5, -0.5);
  sfd::PrandtlIshlinskii<double> lin(linear);
  CHECK(linear.suggested_mu_l() == Approx(0.9));
  for (double xk : x) CHECK(lin.step(xk).v == Approx(0.9 * xk).margin(1e-15));
}

TEST_CASE("Prandtl–Ishlinskii: bad parameters are refused, naming the field", "[nonlinearity][prandtl_ishlinskii]") {
  using P = sfd::PrandtlIshlinskiiParams<double>;
  P p;
  CHECK_THROWS_WITH(sfd::PrandtlIshlinskii<double>(p), "prandtl_ishlinskii.radii: needs at least one play");
  p.radii = Eigen::Vector2d(0.1, 0.2);
  p.weights = Eigen::Vector2d(1, 1);
  p.initial = Eigen::Vector3d::Zero();
  CHECK_THROWS_WITH(sfd::PrandtlIshlinskii<double>(p), "prandtl_ishlinskii.initial: expected a 2x1 matrix, got 3x1");
  p.initial = Eigen::Vector2d::Zero();
  p.radii(1) = -0.1;
  CHECK_THROWS_WITH(sfd::PrandtlIshlinskii<double>(p), "prandtl_ishlinskii.radii: must be >= 0, got -0.1");
  p.radii(1) = 0.1;
  p.weights(0) = 0;
  CHECK_THROWS_WITH(sfd::PrandtlIshlinskii<double>(p), "prandtl_ishlinskii.weights: must be > 0, got 0");
  p.weights(0) = 1;
  p.p0 = -1;
  CHECK_THROWS_WITH(sfd::PrandtlIshlinskii<double>(p), "prandtl_ishlinskii.p0: must be >= 0, got -1");
}
