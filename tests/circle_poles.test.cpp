#include "sfd/circle_poles.hpp"

#include <cmath>
#include <complex>

#include <catch2/catch.hpp>

#include "sfd/indices.hpp"
#include "sfd/observer_synthesis.hpp"
#include "sfd/residual_filter.hpp"
#include "sfd/zero_assignment.hpp"
#include "test_support.hpp"

using sfd::FrequencyBand;
using sfd::MatrixXd;
using sfd::StateSpace;

namespace {

constexpr double circle_T = 0.001;

/// The circle poles that `kind` places, as angles ωT.
std::vector<double> circle_pole_angles(const MatrixXd& A) {
  std::vector<double> out;
  const Eigen::VectorXcd l = sfd::eigenvalues(A);
  for (Eigen::Index i = 0; i < l.size(); ++i)
    if (std::abs(std::abs(l(i)) - 1) < 1e-6) out.push_back(std::abs(std::arg(l(i))));
  return out;
}

/// A random one-output sandwich plant whose first block has circle poles.
sfd::DynamicModel circle_model(std::mt19937_64& rng, int kind) {
  auto plant = sfd::test::random_plant(rng, 3, 2, 1, 1, 2, 2);
  plant.A11 = sfd::test::with_circle_poles(rng, 3, kind);
  return sfd::nominal_model(plant);
}

}  // namespace

TEST_CASE("circle poles: the cancelled system's norm is the original's times |z - lambda|, and finite on the circle",
          "[circle_poles]") {
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    const int kind = int(seed % 4);
    CAPTURE(seed, kind);
    std::mt19937_64 rng(seed);
    const Eigen::Index n = 4 + Eigen::Index(seed % 3), p = 1 + Eigen::Index(seed % 2), m = 1 + Eigen::Index(seed % 3);
    const StateSpace<double> g{sfd::test::with_circle_poles(rng, n, kind), sfd::test::random_matrix(rng, n, m),
                               sfd::test::random_matrix(rng, p, n), sfd::test::random_matrix(rng, p, m, 0.3), circle_T};
    const sfd::CircleCancelled c = sfd::cancel_circle_poles(g);
    CHECK(c.cancelled.size() == (kind == 0 || kind == 2 ? 1u : 2u));
    // What is left has no pole on the circle.
    const Eigen::VectorXcd left = sfd::eigenvalues(c.system.A);
    for (Eigen::Index i = 0; i < left.size(); ++i) CHECK(std::abs(std::abs(left(i)) - 1) > 1e-6);
    sfd::FrequencyResponse original(g), cancelled(c.system);
    const sfd::test::Uniform u{0.0, sfd::pi / circle_T};
    for (int i = 0; i < 50; ++i) {
      const double w = u(rng);
      const std::complex<double> z = std::polar(1.0, w * circle_T);
      double phi = 1;
      for (auto l : c.cancelled) phi *= std::abs(z - l);
      CHECK(cancelled.frobenius_norm(w) == Approx(original.frobenius_norm(w) * phi).epsilon(1e-7));
    }
    for (double a : circle_pole_angles(g.A)) CHECK(std::isfinite(cancelled.frobenius_norm(a / circle_T)));
  }
}

TEST_CASE("circle poles: J* of a plant with an integrator is finite, certified, and the grid's supremum",
          "[circle_poles][indices]") {
  // Independent truth: the ratio of the plant's own (uncancelled) channels on a
  // dense grid kept off the poles, and next to them, where it tends to its limit.
  for (std::uint64_t seed = 1; seed <= 24; ++seed) {
    const int kind = int(seed % 4);
    CAPTURE(seed, kind);
    std::mt19937_64 rng(100 + seed);
    const auto model = circle_model(rng, kind);
    const FrequencyBand band = kind == 2 ? FrequencyBand::full(circle_T) : FrequencyBand{0, 1};
    const auto limit = sfd::design_limit(model, band, circle_T);
    REQUIRE(std::isfinite(limit.value));
    CHECK(limit.value > 0);
    CHECK(limit.status == sfd::ExtremumStatus::Converged);
    CHECK(limit.certified);
    sfd::FrequencyResponse gd(sfd::plant_disturbance_channel(model, circle_T)), gf(sfd::plant_fault_channel(model, circle_T));
    const auto ratio = [&](double w) { return gd.frobenius_norm(w) / gf.frobenius_norm(w); };
    // Nearer than 5e-4 rad/s (ωT = 5e-7) the reference itself is rounding: the
    // similarity puts the pole 1e-16 off the circle, a double one √ε off.
    const auto angles = circle_pole_angles(model.Al);
    const auto near_pole = [&](double w) {
      for (double a : angles)
        if (std::abs(w - a / circle_T) < 5e-4) return true;
      return false;
    };
    double grid = 0;
    std::vector<double> at;
    for (int i = 0; i <= 4000; ++i) at.push_back(band.low + (band.high - band.low) * i / 4000.0);
    for (double a : angles)
      for (double d : {1e-3, -1e-3, 1e-2, -1e-2})
        if (a / circle_T + d >= band.low && a / circle_T + d <= band.high) at.push_back(a / circle_T + d);
    for (double w : at) {
      if (near_pole(w)) continue;
      const double r = ratio(w);
      CAPTURE(w);
      CHECK(r <= limit.value * (1 + 1e-7));
      grid = std::max(grid, r);
    }
    CHECK(limit.value <= grid * (1 + (band.high > 1 ? 1e-4 : 1e-6)));  // the full band's grid is coarser
  }
}

TEST_CASE("circle poles: the pole-space index of an integrating plant equals the observer's, at omega = 0 too",
          "[circle_poles][residual_filter]") {
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    const int kind = seed % 2 ? 0 : 1;
    CAPTURE(seed, kind);
    std::mt19937_64 rng(300 + seed);
    const auto model = circle_model(rng, kind);
    const MatrixXd K1 = sfd::zero_assignment_K1({60.0 + double(seed)}, circle_T);
    const MatrixXd K3 = sfd::choose_K3(model, K1, seed);
    Eigen::VectorXcd poles(model.Al.rows() + K1.rows());
    for (Eigen::Index i = 0; i < poles.size(); ++i) poles(i) = 0.6 + 0.05 * double(i);
    const auto realised = sfd::gains_from_poles(model, K1, K3, poles);
    REQUIRE(realised.gains.K2.size() > 0);
    const auto e = sfd::error_dynamics(model, realised.gains);
    REQUIRE(sfd::spectral_radius(e.A) < 0.99);
    sfd::PoleSpaceIndex psi(model, K1, FrequencyBand::full(circle_T), FrequencyBand{0, 1}, circle_T);
    const auto a = psi.evaluate(sfd::eigenvalues(e.A));
    const auto b = sfd::performance_index(e, FrequencyBand::full(circle_T), FrequencyBand{0, 1}, circle_T);
    REQUIRE(std::isfinite(a.J));
    CHECK(a.J == Approx(b.J).epsilon(1e-7));
    CHECK(a.hinf.value == Approx(b.hinf.value).epsilon(1e-7));
    CHECK(a.hminus.value == Approx(b.hminus.value).epsilon(1e-7));
    // And no design beats J*: the bound holds with the limit at the pole.
    CHECK(b.J >= sfd::design_limit(model, FrequencyBand{0, 1}, circle_T).value * (1 - 1e-9));
  }
}
