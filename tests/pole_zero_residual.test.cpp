#include "sfd/pole_zero_residual.hpp"

#include <random>

#include <catch2/catch.hpp>

#include "sfd/batch_residual.hpp"
#include "sfd/observer.hpp"
#include "sfd/observer_synthesis.hpp"
#include "sfd/paper_example.hpp"
#include "test_support.hpp"

using sfd::MatrixXd;
using sfd::VectorXd;

namespace {

/// The largest |r(k) − observer residual(k)| over the record, relative to the
/// largest |r|, for the filter of the given poles (those the gains place).
double relative_to_observer(const sfd::DynamicModel& model, const sfd::DynamicGains& g, const MatrixXd& u,
                            const VectorXd& y, const Eigen::VectorXcd& poles) {
  sfd::DynamicObserver<> obs(model.Al, model.B, model.C, g);
  const auto filter = sfd::PoleZeroFilter::of(sfd::eigenvalues(g.K1), poles);
  VectorXd r;
  sfd::PredictionError(model).apply(u, y, r);
  filter.apply(r);
  double worst = 0, scale = 0;
  for (Eigen::Index k = 0; k < y.size(); ++k) {
    const double expected = obs.step(u.row(k).transpose(), y.segment(k, 1))(0);
    worst = std::max(worst, std::abs(r(k) - expected));
    scale = std::max(scale, std::abs(expected));
  }
  return worst / scale;
}

}  // namespace

TEST_CASE("pole-zero residual: the observer's residual from its poles and K1's zeros, the paper's gains",
          "[pole_zero_residual]") {
  const auto model = sfd::nominal_model(sfd::paper::plant<double, sfd::DynamicDims>());
  const auto g = sfd::paper::gains<double, sfd::Dynamic, sfd::Dynamic, sfd::Dynamic>();
  const sfd::test::Uniform unit{-1, 1};
  std::mt19937_64 rng(5);
  MatrixXd u(2000, 1);
  VectorXd y(2000);
  for (Eigen::Index k = 0; k < y.size(); ++k) {
    u(k, 0) = std::sin(0.01 * double(k)) + 0.1 * unit(rng);
    y(k) = 3 + unit(rng);  // an offset the model does not explain, and noise
  }
  // 3e-12 measured: the slow poles near z = 1 amplify the rounding of the FIR stage.
  const Eigen::VectorXcd poles = sfd::eigenvalues(sfd::residual_kernel(model.Al, model.C, g).Phi);
  CHECK(relative_to_observer(model, g, u, y, poles) <= 1e-11);
}

TEST_CASE("pole-zero residual: random plants, gains and data, unstable plants included", "[pole_zero_residual]") {
  std::mt19937_64 rng(17);
  int checked = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Eigen::Index n1 = 1 + Eigen::Index(rng() % 3), n2 = 1 + Eigen::Index(rng() % 3), m = Eigen::Index(rng() % 7);
    auto plant = sfd::test::random_plant(rng, n1, n2, 2, 1, 1, 1);
    if (trial % 4 == 0) plant.A22 = sfd::test::random_stable(rng, n2, 1.05);  // a growing mode
    const auto model = sfd::nominal_model(plant);
    const Eigen::Index n = n1 + n2;
    // Gains that place random poles: Ã stable even where Al is not.
    const MatrixXd K1 = m ? sfd::test::random_stable(rng, m, 0.9) : MatrixXd(0, 0);
    const MatrixXd K3 = sfd::test::random_matrix(rng, n, m, 0.5);
    Eigen::VectorXcd poles(n + m);
    const sfd::test::Uniform radius{0.1, 0.9}, angle{0.0, 3.14};
    for (Eigen::Index i = 0; i + 1 < poles.size(); i += 2) {
      poles(i) = std::polar(radius(rng), angle(rng));
      poles(i + 1) = std::conj(poles(i));
    }
    if (poles.size() % 2) poles(poles.size() - 1) = radius(rng) - 0.5;
    const auto placed = sfd::gains_from_poles(model, K1, K3, poles);
    if (placed.placement.status != sfd::PlacementStatus::Placed) continue;
    const sfd::DynamicGains& g = placed.gains;
    const MatrixXd u = sfd::test::random_matrix(rng, 400, 2);
    const VectorXd y = sfd::test::random_matrix(rng, 400, 1);
    CAPTURE(trial, n, m);
    // Large gains (up to 1e5 here) cost the observer's own recursion accuracy, not the filter's.
    // Worst measured 1.0e-12 × gain (Clang 14; the next trial 8e-14): the bound leaves the
    // compilers' rounding room.
    const double gain = std::max({1.0, g.K2.norm(), g.K4.norm()});
    CHECK(relative_to_observer(model, g, u, y, poles) <= 1e-11 * gain);
    ++checked;
  }
  CHECK(checked >= 30);
}

TEST_CASE("pole-zero residual: sections multiply out to the roots' polynomial", "[pole_zero_residual]") {
  Eigen::VectorXcd roots(5);
  roots << std::complex<double>(0.3, 0.4), std::complex<double>(0.3, -0.4), 0.5, -0.2, 0.9;
  const VectorXd c = sfd::polynomial_of(sfd::sections_of(roots), 5);
  // Π (1 − λ q⁻¹) at q⁻¹ = x, against the coefficients, at a few points.
  for (double x : {-1.3, -0.4, 0.2, 0.7, 2.0}) {
    std::complex<double> product = 1;
    for (Eigen::Index i = 0; i < roots.size(); ++i) product *= 1.0 - roots(i) * x;
    double value = 0;
    for (Eigen::Index i = c.size() - 1; i >= 0; --i) value = value * x + c(i);
    CHECK(value == Approx(product.real()).epsilon(1e-14));
  }
  Eigen::VectorXcd unpaired(2);
  unpaired << std::complex<double>(0.3, 0.4), std::complex<double>(0.3, 0.4);
  CHECK_THROWS_WITH(sfd::sections_of(unpaired), "roots: are not closed under conjugation");
}
