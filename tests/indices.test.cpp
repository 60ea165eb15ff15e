#include "sfd/indices.hpp"

#include <limits>

#include <catch2/catch.hpp>

#include "hamiltonian_hinf.hpp"
#include "sfd/paper_example.hpp"
#include "test_support.hpp"

using sfd::FrequencyBand;
using sfd::MatrixXd;
using sfd::StateSpace;

namespace {

/// 1/((z − p)(z − p̄)), p = r e^{jθ0}, in companion form.
StateSpace<double> resonance(double r, double theta0) {
  MatrixXd A(2, 2);
  A << 2 * r * std::cos(theta0), -r * r, 1, 0;
  return {A, (MatrixXd(2, 1) << 1, 0).finished(), (MatrixXd(1, 2) << 0, 1).finished(), MatrixXd::Zero(1, 1), 0.01};
}

StateSpace<double> random_system(std::mt19937_64& rng, Eigen::Index n, Eigen::Index nw) {
  const sfd::test::Uniform u{0.0, 1.0};
  return {sfd::test::random_stable(rng, n, 0.3 + 0.69 * u(rng)), sfd::test::random_matrix(rng, n, nw),
          sfd::test::random_matrix(rng, 1, n), sfd::test::random_matrix(rng, 1, nw, 0.5), 0.01};
}

}  // namespace

TEST_CASE("H-inf,F: first-order closed forms, peak at 0 or pi/T", "[indices]") {
  const double T = 0.01;
  for (double a : {0.7, -0.7}) {
    CAPTURE(a);
    StateSpace<double> s{MatrixXd::Constant(1, 1, a), MatrixXd::Constant(1, 1, 1.0), MatrixXd::Constant(1, 1, 3.0),
                         MatrixXd::Zero(1, 1), T};
    const auto r = sfd::hinf_f(s, FrequencyBand::full(T));
    CHECK(r.value == Approx(3.0 / (1 - std::abs(a))).epsilon(1e-12));
    CHECK(r.omega == Approx(a > 0 ? 0.0 : sfd::pi / T).margin(1e-6));
    const auto m = sfd::hminus_f(s, FrequencyBand::full(T));
    CHECK(m.value == Approx(3.0 / (1 + std::abs(a))).epsilon(1e-12));
  }
}

TEST_CASE("H-inf,F: a lightly damped resonance, and the sharp peak a grid misses", "[indices]") {
  const double T = 0.01;
  for (double r : {0.95, 0.9995}) {
    CAPTURE(r);
    const double theta0 = 318.5 * sfd::pi / 999;  // halfway between two points of the 1000-point grid below
    const double peak = 1 / (std::sin(theta0) * (1 - r * r));
    const double theta_peak = std::acos((1 + r * r) * std::cos(theta0) / (2 * r));
    const auto s = resonance(r, theta0);
    const auto res = sfd::hinf_f(s, FrequencyBand::full(T));
    CHECK(res.value == Approx(peak).epsilon(1e-8));
    CHECK(res.omega == Approx(theta_peak / T).epsilon(1e-6));
    CHECK(res.value_accuracy <= 1e-8 * res.value);
    const auto ls = sfd::test::hinf_norm_hamiltonian(s);
    CHECK(ls.value == Approx(peak).epsilon(1e-8));
    if (r > 0.999) {
      // A 1000-point uniform grid is off by a factor of two or more here.
      sfd::FrequencyResponse fr(s);
      double grid = 0;
      for (int i = 0; i < 1000; ++i) grid = std::max(grid, fr.frobenius_norm(sfd::pi / T * i / 999.0));
      CAPTURE(grid / peak);
      CHECK(grid < 0.5 * peak);
    }
  }
}

TEST_CASE("H-inf,F: the sweep equals the level-set value on 200 random stable systems", "[indices][level_set]") {
  const double T = 0.01;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    CAPTURE(seed);
    std::mt19937_64 rng(seed);
    const auto s = random_system(rng, 2 + Eigen::Index(seed % 11), 1 + Eigen::Index(seed % 3));
    const auto sweep = sfd::hinf_f(s, FrequencyBand::full(T));
    const auto ls = sfd::test::hinf_norm_hamiltonian(s);
    CAPTURE(sweep.value, sweep.omega, ls.value, ls.omega);
    CHECK(sweep.value == Approx(ls.value).epsilon(1e-8));
  }
}

TEST_CASE("indices: the paper's gains (docs/method.md §5.2)", "[indices][paper]") {
  const double T = sfd::paper::sample_time;
  const auto model = sfd::nominal_model(sfd::paper::plant());
  const auto g = sfd::paper::gains();
  const auto e = sfd::error_dynamics(model, g);
  sfd::FrequencyResponse gd(sfd::disturbance_channel(e, T)), gf(sfd::fault_channel(e, T));
  for (double w : {6.0, 20.0}) {
    CAPTURE(w);
    CHECK(gd.frobenius_norm(w) < 1e-8);
    CHECK(gf.frobenius_norm(w) < 1e-8);
  }
  const auto idx = sfd::performance_index(model, g, FrequencyBand::full(T), FrequencyBand{0.0, 1.0}, T);
  CHECK(idx.hinf.value == Approx(5.3480837893).epsilon(1e-9));
  CHECK(idx.hinf.omega == Approx(1.1440).margin(1e-3));
  CHECK(idx.hminus.value == Approx(0.4574973344).epsilon(1e-9));
  CHECK(idx.hminus.omega == Approx(0.0).margin(1e-6));
  CHECK(idx.J == Approx(11.689869).epsilon(1e-7));
  const auto limit = sfd::design_limit(model, FrequencyBand{0.0, 1.0}, T);
  CHECK(limit.value == Approx(11.466753).epsilon(1e-7));
  CHECK(idx.J / limit.value >= 1.0);
  CHECK(idx.J / limit.value == Approx(1.019458).epsilon(1e-6));
  // Level set certifies the full-band sweep (p = 1).
  CHECK(sfd::test::hinf_norm_hamiltonian(sfd::disturbance_channel(e, T)).value == Approx(idx.hinf.value).epsilon(1e-8));
  // Conventional observer.
  const auto ec = sfd::error_dynamics(model, sfd::paper::conventional_gains());
  const auto hc = sfd::hinf_f(sfd::disturbance_channel(ec, T), FrequencyBand::full(T));
  CHECK(hc.value == Approx(5.2143685534).epsilon(1e-9));
  CHECK(hc.omega == Approx(10.2548).margin(1e-3));
}

TEST_CASE("indices: J* bounds J for the conventional observer and random gains too", "[indices]") {
  const double T = sfd::paper::sample_time;
  const auto model = sfd::nominal_model(sfd::paper::plant());
  const FrequencyBand fault{0.0, 1.0};
  const double limit = sfd::design_limit(model, fault, T).value;
  const auto conv = sfd::performance_index(model, sfd::paper::conventional_gains(), FrequencyBand::full(T), fault, T);
  CHECK(conv.J >= limit * (1 - 1e-9));
  std::mt19937_64 rng(11);
  int stable = 0;
  for (int i = 0; i < 40; ++i) {
    auto g = sfd::paper::gains<double, sfd::Dynamic, sfd::Dynamic, sfd::Dynamic>();
    g.K2 += sfd::test::random_matrix(rng, 4, 1, 0.05);
    g.K3 += sfd::test::random_matrix(rng, 4, 4, 0.05);
    g.K4 += sfd::test::random_matrix(rng, 4, 1, 0.05);
    if (sfd::spectral_radius(sfd::error_dynamics(model, g).A) >= 1) continue;
    ++stable;
    const auto p = sfd::performance_index(model, g, FrequencyBand::full(T), fault, T);
    CHECK(p.J >= limit * (1 - 1e-9));
  }
  CHECK(stable > 10);
}

TEST_CASE("indices: configuration errors and unstable systems", "[indices][errors]") {
  const double T = sfd::paper::sample_time;
  const auto model = sfd::nominal_model(sfd::paper::plant());
  const auto g = sfd::paper::gains();
  CHECK_THROWS_WITH(sfd::performance_index(model, g, FrequencyBand::full(T), FrequencyBand{0.0, 7.0}, T),
                    Catch::StartsWith("fault_band: [0, 7] rad/s contains the frequency 6 rad/s assigned by K1"));
  CHECK_THROWS_WITH(sfd::performance_index(model, g, FrequencyBand::full(T), FrequencyBand{2.0, 1.0}, T),
                    "fault_band: is empty: high (1) < low (2)");
  CHECK_THROWS_WITH(sfd::performance_index(model, g, FrequencyBand{0, 400}, FrequencyBand{0.0, 1.0}, T),
                    Catch::StartsWith("disturbance_band: high limit 400 rad/s is above pi/T"));
  CHECK_THROWS_WITH(sfd::hinf_f(sfd::disturbance_channel(sfd::error_dynamics(model, g), T), FrequencyBand{-1, 1}),
                    "disturbance_band: low limit must be >= 0, got -1");
  StateSpace<double> unstable{MatrixXd::Constant(1, 1, 1.01), MatrixXd::Constant(1, 1, 1.0),
                              MatrixXd::Constant(1, 1, 1.0), MatrixXd::Zero(1, 1), T};
  const auto u = sfd::hinf_f(unstable, FrequencyBand::full(T));
  CHECK(std::isinf(u.value));
  CHECK(u.status == sfd::ExtremumStatus::Unstable);
  CHECK(std::isinf(sfd::test::hinf_norm_hamiltonian(unstable).value));
}
