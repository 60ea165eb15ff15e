#include "sfd/index_gradient.hpp"

#include <random>

#include <catch2/catch.hpp>

#include "sfd/indices.hpp"
#include "sfd/stability.hpp"
#include "sfd/zero_assignment.hpp"
#include "test_support.hpp"

namespace {

/// The gains moved by h along one entry of K2, K3 or K4 (k = 0, 1, 2), entry i.
sfd::DynamicGains moved(sfd::DynamicGains g, int k, Eigen::Index i, double h) {
  (k == 0 ? g.K2 : k == 1 ? g.K3 : g.K4).data()[i] += h;
  return g;
}

const sfd::MatrixXd& part(const sfd::GainGradient& d, int k) { return k == 0 ? d.K2 : k == 1 ? d.K3 : d.K4; }

/// A random stable design on a random plant with p outputs.
struct Case {
  sfd::DynamicModel model;
  sfd::DynamicGains g;
};
Case random_case(std::uint64_t seed, Eigen::Index p) {
  std::mt19937_64 rng(seed);
  for (;;) {
    Case c{sfd::nominal_model(sfd::test::random_plant(rng, 2, 2, 1, p, 2, 2)), {}};
    c.g.K1 = sfd::zero_assignment_K1({10.0}, 0.01);
    c.g.K2 = sfd::test::random_matrix(rng, 2, p, 0.3);
    c.g.K3 = sfd::test::random_matrix(rng, 4, 2, 0.3);
    c.g.K4 = sfd::test::random_matrix(rng, 4, p, 0.3);
    if (sfd::spectral_radius(sfd::error_dynamics(c.model, c.g).A) < 0.995) return c;
  }
}

}  // namespace

TEST_CASE("index gradient: d||G(w)||_F^2 by every gain entry equals central differences", "[index_gradient]") {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const Eigen::Index p = 1 + Eigen::Index(seed % 2);
    const Case c = random_case(seed, p);
    for (bool disturbance : {true, false}) {
      for (double w : {0.0, 3.7, 61.0}) {
        CAPTURE(seed, p, disturbance, w);
        sfd::GainGradient d;
        const double phi = sfd::frobenius_gradient(c.model, sfd::error_dynamics(c.model, c.g), disturbance, w, 0.01, d);
        // The value is the frequency response's: an independent evaluation.
        const sfd::StateSpace sys = disturbance ? sfd::disturbance_channel(sfd::error_dynamics(c.model, c.g), 0.01)
                                                : sfd::fault_channel(sfd::error_dynamics(c.model, c.g), 0.01);
        CHECK(phi == Approx(std::pow(sfd::FrequencyResponse(sys).frobenius_norm(w), 2)).epsilon(1e-10));
        double worst = 0, scale = 0;
        for (int k = 0; k < 3; ++k)
          for (Eigen::Index i = 0; i < part(d, k).size(); ++i) {
            const double h = 1e-6;
            sfd::GainGradient unused;
            const double up = sfd::frobenius_gradient(c.model, sfd::error_dynamics(c.model, moved(c.g, k, i, h)),
                                                      disturbance, w, 0.01, unused);
            const double down = sfd::frobenius_gradient(c.model, sfd::error_dynamics(c.model, moved(c.g, k, i, -h)),
                                                        disturbance, w, 0.01, unused);
            worst = std::max(worst, std::abs((up - down) / (2 * h) - part(d, k).data()[i]));
            scale = std::max(scale, std::abs(part(d, k).data()[i]));
          }
        CHECK(scale > 0);
        CHECK(worst <= 1e-6 * std::max(1.0, scale));
      }
    }
  }
}

TEST_CASE("index gradient: grad log J at the extremal frequencies equals central differences of log J",
          "[index_gradient]") {
  const sfd::FrequencyBand dband{0.0, sfd::pi / 0.01}, fband{0.0, 1.0};
  int checked = 0;
  for (std::uint64_t seed = 11; seed <= 16; ++seed) {
    const Eigen::Index p = 1 + Eigen::Index(seed % 2);
    const Case c = random_case(seed, p);
    const auto log_J = [&](const sfd::DynamicGains& g) {
      return std::log(sfd::performance_index(sfd::error_dynamics(c.model, g), dband, fband, 0.01).J);
    };
    const auto e = sfd::error_dynamics(c.model, c.g);
    const auto idx = sfd::performance_index(e, dband, fband, 0.01);
    sfd::GainGradient d;
    const double value = sfd::log_J_gradient(c.model, e, idx.hinf.omega, idx.hminus.omega, 0.01, d);
    CHECK(value == Approx(std::log(idx.J)).epsilon(1e-9));
    double worst = 0, scale = 0;
    for (int k = 0; k < 3; ++k)
      for (Eigen::Index i = 0; i < part(d, k).size(); ++i) {
        const double h = 1e-6;
        const double fd = (log_J(moved(c.g, k, i, h)) - log_J(moved(c.g, k, i, -h))) / (2 * h);
        worst = std::max(worst, std::abs(fd - part(d, k).data()[i]));
        scale = std::max(scale, std::abs(part(d, k).data()[i]));
      }
    CAPTURE(seed, p, worst, scale, idx.hinf.omega, idx.hminus.omega);
    CHECK(worst <= 1e-4 * std::max(1.0, scale));
    ++checked;
  }
  CHECK(checked == 6);
}
