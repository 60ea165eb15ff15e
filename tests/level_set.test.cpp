// The level-set certificate (level_set.hpp) against systems built to defeat a
// sweep: poles and zeros close to the unit circle at random angles (between
// any grid's points), narrow bands, band edges on a peak, peaks at π/T, one
// and two outputs. The truth is independent of the library's evaluator and
// grid: the dense LU response on a grid of its own, refined by golden section,
// plus the known pole and zero angles.

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "test_support.hpp"

#include "hamiltonian_hinf.hpp"
#include "sfd/frequency_response.hpp"
#include "sfd/indices.hpp"
#include "sfd/level_set.hpp"

namespace {

using sfd::FrequencyBand;
using sfd::MatrixXd;
using sfd::StateSpace;

/// Series connection: u → first → second → y.
StateSpace<double> series(const StateSpace<double>& first, const StateSpace<double>& second) {
  const Eigen::Index n1 = first.A.rows(), n2 = second.A.rows();
  StateSpace<double> s{MatrixXd::Zero(n1 + n2, n1 + n2), MatrixXd(n1 + n2, first.B.cols()),
                       MatrixXd(second.C.rows(), n1 + n2), second.D * first.D, first.dt};
  s.A.topLeftCorner(n1, n1) = first.A;
  s.A.bottomLeftCorner(n2, n1) = second.B * first.C;
  s.A.bottomRightCorner(n2, n2) = second.A;
  s.B << first.B, second.B * first.D;
  s.C << second.D * first.C, second.C;
  return s;
}

/// 1 − 10^−[2, 4]: lightly damped, resonances 1e-4 … 1e-2 rad wide.
double light_radius(std::mt19937_64& rng) {
  return 1 - std::pow(10.0, -2 - 2 * sfd::test::Uniform{0, 1}(rng));
}

/// A system built to defeat a sweep, in a well-conditioned realisation:
/// notch sections (zeros near the circle, poles at radius 0.5 at the same
/// angle), then resonances (modal 2×2 blocks near the circle) at random
/// angles — between any grid's points — and, sometimes, a real pole near −1
/// (a peak at π/T). The first output is that chain from the first input;
/// other inputs and outputs are random.
struct Adversary {
  StateSpace<double> sys;
  std::vector<double> critical;  ///< pole and zero angles [rad/s]
};

Adversary adversary(std::mt19937_64& rng, int resonances, int notches, int p, int m, double T) {
  const sfd::test::Uniform u{-1, 1}, angle{0, sfd::pi};
  Adversary adv;
  StateSpace<double> chain{MatrixXd(0, 0), MatrixXd(0, 1), MatrixXd(1, 0), MatrixXd::Ones(1, 1), T};
  for (int i = 0; i < notches; ++i) {  // (z² − 2ρ cos θ z + ρ²)/(z² − cos θ z + 0.25)
    const double th = angle(rng), rho = light_radius(rng);
    const double a1 = -std::cos(th), a2 = 0.25, b1 = -2 * rho * std::cos(th), b2 = rho * rho;
    StateSpace<double> notch{MatrixXd(2, 2), MatrixXd(2, 1), MatrixXd(1, 2), MatrixXd::Ones(1, 1), T};
    notch.A << 0, 1, -a2, -a1;
    notch.B << 0, 1;
    notch.C << b2 - a2, b1 - a1;
    chain = series(chain, notch);
    adv.critical.push_back(th / T);
  }
  const bool nyquist = rng() % 4 == 0;
  const Eigen::Index nr = 2 * resonances + (nyquist ? 1 : 0);
  StateSpace<double> modes{MatrixXd::Zero(nr, nr), MatrixXd(nr, 1), MatrixXd(1, nr), MatrixXd::Constant(1, 1, 0.1), T};
  for (int i = 0; i < resonances; ++i) {
    const double th = angle(rng), r = light_radius(rng);
    modes.A.block(2 * i, 2 * i, 2, 2) << r * std::cos(th), -r * std::sin(th), r * std::sin(th), r * std::cos(th);
    adv.critical.push_back(th / T);
  }
  if (nyquist) {
    modes.A(nr - 1, nr - 1) = -light_radius(rng);
    adv.critical.push_back(sfd::pi / T);
  }
  for (Eigen::Index i = 0; i < nr; ++i) modes.B(i, 0) = u(rng), modes.C(0, i) = u(rng);
  chain = series(chain, modes);
  const Eigen::Index n = chain.A.rows();
  adv.sys = {chain.A, MatrixXd(n, m), MatrixXd(p, n), MatrixXd(p, m), T};
  adv.sys.B.col(0) = chain.B;
  adv.sys.C.row(0) = chain.C;
  adv.sys.D(0, 0) = chain.D(0, 0);
  for (int c = 1; c < m; ++c) {
    for (Eigen::Index i = 0; i < n; ++i) adv.sys.B(i, c) = u(rng);
    adv.sys.D(0, c) = 0.1 * u(rng);
  }
  for (int r = 1; r < p; ++r) {
    for (Eigen::Index i = 0; i < n; ++i) adv.sys.C(r, i) = u(rng);
    for (int c = 0; c < m; ++c) adv.sys.D(r, c) = 0.1 * u(rng);
  }
  return adv;
}

/// ‖G‖_F by a dense LU at this frequency: the reference evaluator.
double dense_norm(const StateSpace<double>& s, double w) {
  return sfd::frequency_response_dense(s, w).norm();
}

/// The band's extremum by brute force: 2000 points, the critical angles and
/// their neighbourhoods, golden section around the best few.
double brute_extremum(const StateSpace<double>& s, const FrequencyBand& band, int sign,
                      const std::vector<double>& critical) {
  std::vector<double> w;
  for (int i = 0; i <= 2000; ++i) w.push_back(band.low + (band.high - band.low) * i / 2000.0);
  for (double c : critical)
    for (double o : {0.0, -1e-3, 1e-3, -1e-2, 1e-2, -1e-1, 1e-1})
      if (c + o >= band.low && c + o <= band.high) w.push_back(c + o);
  std::sort(w.begin(), w.end());
  std::vector<double> v;
  for (double x : w) v.push_back(sign * dense_norm(s, x));
  double best = *std::max_element(v.begin(), v.end());
  const double top = best;
  for (std::size_t i = 0; i < w.size(); ++i) {
    if ((i > 0 && v[i] < v[i - 1]) || (i + 1 < w.size() && v[i] < v[i + 1])) continue;
    if (v[i] < top - 0.5 * std::abs(top)) continue;  // far from the best: cannot be the extremum
    double lo = w[i == 0 ? 0 : i - 1], hi = w[std::min(i + 1, w.size() - 1)];
    for (int k = 0; k < 100 && hi - lo > 1e-13 * std::max(1.0, hi); ++k) {
      const double a = hi - 0.618 * (hi - lo), b = lo + 0.618 * (hi - lo);
      if (sign * dense_norm(s, a) > sign * dense_norm(s, b)) hi = b;
      else lo = a;
    }
    best = std::max(best, sign * dense_norm(s, 0.5 * (lo + hi)));
  }
  return sign * best;
}

}  // namespace

TEST_CASE("level set: certified band extrema on 1200 adversarial systems", "[level_set][indices]") {
  const double T = 0.01, top = sfd::pi / T;
  int cases = 0, certified = 0, sweep_missed = 0, against_hamiltonian = 0;
  double worst = 0;
  for (std::uint64_t seed = 1; seed <= 1200; ++seed) {
    CAPTURE(seed);
    std::mt19937_64 rng(seed);
    const int resonances = 1 + int(seed % 3), notches = int(seed / 3 % 3), p = seed % 2 ? 1 : 2,
              m = 1 + int(seed / 2 % 3);
    const Adversary adv = adversary(rng, resonances, notches, p, m, T);
    const sfd::test::Uniform u{0, 1};
    // The band: the whole range, a narrow one, or one with an edge on a critical angle.
    FrequencyBand band = FrequencyBand::full(T);
    const double c = adv.critical[rng() % adv.critical.size()];
    switch (seed % 4) {
      case 1: {
        const double width = top * std::pow(10.0, -3 * u(rng)), low = (top - width) * u(rng);
        band = {low, low + width};
        break;
      }
      case 2: band = {c, std::min(top, c + top * u(rng))}; break;
      case 3: band = {std::max(0.0, c - top * u(rng)), c}; break;
      default: break;
    }
    if (!(band.high > band.low)) continue;
    const sfd::Poles poles(adv.sys.A);
    if (!sfd::strictly_stable(poles.spectral_radius)) continue;
    ++cases;
    sfd::FrequencyResponse fr(adv.sys);
    for (int sign : {+1, -1}) {
      CAPTURE(sign, band.low, band.high, resonances, notches, p, m);
      const auto sweep = sign > 0 ? sfd::hinf_f(adv.sys, band, poles, false) : sfd::hminus_f(adv.sys, band, poles, false);
      const auto cert = sign > 0 ? sfd::hinf_f(adv.sys, band, poles) : sfd::hminus_f(adv.sys, band, poles);
      const double truth = brute_extremum(adv.sys, band, sign, adv.critical);
      CAPTURE(sweep.value, cert.value, cert.omega, truth);
      REQUIRE(cert.certified);
      certified += cert.certified;
      // Attained where it says, and nothing in the band beyond it.
      CHECK(fr.frobenius_norm(cert.omega) == Approx(cert.value).epsilon(1e-12));
      CHECK(cert.omega >= band.low);
      CHECK(cert.omega <= band.high);
      worst = std::max(worst, std::abs(truth - cert.value) / cert.value);
      CHECK(std::abs(truth - cert.value) <= 1e-9 * cert.value);
      if (sign * (sweep.value - cert.value) < -1e-9 * cert.value) ++sweep_missed;
    }
    if ((p == 1 || m == 1) && band.low == 0 && band.high == top) {  // another method for the whole band
      const auto h = sfd::test::hinf_norm_hamiltonian(adv.sys, 1e-12);
      CHECK(sfd::hinf_f(adv.sys, band, poles).value == Approx(h.value).epsilon(1e-9));
      ++against_hamiltonian;
    }
  }
  WARN("level-set battery: " << cases << " systems, " << certified << " certified extrema, " << sweep_missed
                             << " where the sweep alone missed by > 1e-9, " << against_hamiltonian
                             << " against the Hamiltonian; worst relative difference from brute force " << worst);
  CHECK(cases >= 1000);
  CHECK(sweep_missed > 0);  // the battery does reach what a sweep misses
}

TEST_CASE("level set: crossings of a first-order system are where |G| meets the level", "[level_set]") {
  // G(z) = 1/(z − a): |G(e^{jθ})|² = 1/(1 − 2a cos θ + a²) = γ²  ⇔  cos θ = (1 + a² − 1/γ²)/(2a).
  const double a = 0.6, T = 0.1;
  const StateSpace<double> g{MatrixXd::Constant(1, 1, a), MatrixXd::Ones(1, 1), MatrixXd::Ones(1, 1),
                             MatrixXd::Zero(1, 1), T};
  const auto sets = sfd::LevelSets::frobenius(g);
  for (double gamma : {0.7, 1.0, 1.5, 2.0}) {
    CAPTURE(gamma);
    bool ok = false;
    const auto cross = sets.crossings(gamma, T, ok);
    REQUIRE(ok);
    REQUIRE(cross.size() >= 1);
    const double theta = std::acos((1 + a * a - 1 / (gamma * gamma)) / (2 * a));
    for (double w : cross) CHECK(w * T == Approx(theta).epsilon(1e-9));
  }
  bool ok = false;
  CHECK(sets.crossings(3.0, T, ok).empty());  // above the peak 1/(1 − a) = 2.5
  CHECK(ok);
}

TEST_CASE("level set: J* of a ratio is certified and bounds J for one output", "[level_set][indices]") {
  // Random one-output plants and gains: a certified J never falls below a certified J*.
  const double T = 0.01;
  for (std::uint64_t seed = 1; seed <= 60; ++seed) {
    CAPTURE(seed);
    std::mt19937_64 rng(seed);
    const Adversary plant = adversary(rng, 1 + int(seed % 2), int(seed % 2), 1, 2, T);
    // Plant channels: Gyd* from the first input, Gyf from the second.
    const StateSpace<double> yd{plant.sys.A, plant.sys.B.col(0), plant.sys.C, plant.sys.D.col(0), T};
    const StateSpace<double> yf{plant.sys.A, plant.sys.B.col(1), plant.sys.C, plant.sys.D.col(1), T};
    sfd::FrequencyResponse gd(yd), gf(yf);
    const FrequencyBand fault{0, 1 + 50 * double(seed % 5)};
    auto ratio = [&](double w) { return gd.frobenius_norm(w) / gf.frobenius_norm(w); };
    sfd::BandExtremum r = sfd::band_extremum(ratio, fault, +1, {}, 16);
    const double swept = r.value;
    sfd::certify_extremum(r, ratio, sfd::LevelSets::ratio(yd, yf), fault, +1, T);
    REQUIRE(r.certified);
    CHECK(r.value >= swept);
    // Brute force on the ratio, dense evaluator.
    double brute = 0;
    for (int i = 0; i <= 20000; ++i) {
      const double w = fault.low + (fault.high - fault.low) * i / 20000.0;
      brute = std::max(brute, dense_norm(yd, w) / dense_norm(yf, w));
    }
    CHECK(brute <= r.value * (1 + 1e-9));
  }
}
