#include "sfd/residual_filter.hpp"

#include <catch2/catch.hpp>

#include "sfd/observer_synthesis.hpp"
#include "sfd/paper_example.hpp"
#include "test_support.hpp"

using sfd::FrequencyBand;
using sfd::MatrixXd;

TEST_CASE("residual filter: |R| times the plant's transfers equals the observer's, at every frequency",
          "[residual_filter]") {
  // docs/method.md §4.5 for random gains on the paper plant and on random one-output plants.
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    CAPTURE(seed);
    std::mt19937_64 rng(seed);
    const auto plant = seed % 2 ? sfd::paper::plant<double, sfd::DynamicDims>()
                                : sfd::test::random_plant(rng, 2 + seed % 3, 2 + seed % 2, 1, 1, 2, 2);
    const auto model = sfd::nominal_model(plant);
    const double T = 0.01;
    const MatrixXd K1 = sfd::zero_assignment_K1({15.5 + double(seed), 40.0}, T);
    sfd::DynamicGains g;
    g.K1 = K1;
    g.K2 = sfd::test::random_matrix(rng, 4, 1, 0.3);
    g.K3 = sfd::test::random_matrix(rng, model.Al.rows(), 4, 0.3);
    g.K4 = sfd::test::random_matrix(rng, model.Al.rows(), 1, 0.3);
    const auto e = sfd::error_dynamics(model, g);
    Eigen::EigenSolver<MatrixXd> es(e.A, false);
    sfd::PoleSpaceIndex psi(model, K1, FrequencyBand::full(T), FrequencyBand{0, 1}, T);
    sfd::FrequencyResponse gd(sfd::disturbance_channel(e, T)), gf(sfd::fault_channel(e, T));
    sfd::FrequencyResponse pd(sfd::plant_disturbance_channel(model, T)), pf(sfd::plant_fault_channel(model, T));
    for (int i = 0; i <= 40; ++i) {
      const double w = sfd::pi / T * i / 40.0 + 0.37;  // off the assigned frequencies
      const double R = psi.filter_gain(es.eigenvalues(), w);
      CHECK(R * pd.frobenius_norm(w) == Approx(gd.frobenius_norm(w)).epsilon(1e-9));
      CHECK(R * pf.frobenius_norm(w) == Approx(gf.frobenius_norm(w)).epsilon(1e-9));
    }
    if (sfd::spectral_radius(e.A) < 1) {
      const auto a = psi.evaluate(es.eigenvalues());
      const auto b = sfd::performance_index(e, FrequencyBand::full(T), FrequencyBand{0, 1}, T);
      CHECK(a.J == Approx(b.J).epsilon(1e-8));
    }
  }
}

TEST_CASE("residual filter: bad input", "[residual_filter][errors]") {
  const auto model = sfd::nominal_model(sfd::paper::plant());
  const double T = 0.01;
  const MatrixXd K1 = sfd::zero_assignment_K1({20.0, 6.0}, T);
  CHECK_THROWS_WITH(sfd::PoleSpaceIndex(model, K1, FrequencyBand::full(T), FrequencyBand{0, 10}, T),
                    Catch::StartsWith("fault_band: [0, 10] rad/s contains the frequency"));
  sfd::PoleSpaceIndex psi(model, K1, FrequencyBand::full(T), FrequencyBand{0, 1}, T);
  CHECK_THROWS_WITH(psi.evaluate(Eigen::VectorXcd::Zero(3)), "poles: expected 8 closed-loop poles, got 3");
  Eigen::VectorXcd unstable = Eigen::VectorXcd::Constant(8, 0.5);
  unstable(0) = 1.2;
  CHECK(std::isinf(psi.evaluate(unstable).J));
}
