#include "sfd/pole_placement.hpp"

#include <Eigen/SVD>

#include <catch2/catch.hpp>

#include "sfd/observer_synthesis.hpp"
#include "sfd/paper_example.hpp"
#include "test_support.hpp"

using sfd::MatrixXd;

namespace {

Eigen::VectorXcd random_poles(std::mt19937_64& rng, Eigen::Index n) {
  const sfd::test::Uniform u{0.0, 1.0};
  Eigen::VectorXcd p(n);
  for (Eigen::Index i = 0; i < n;) {
    if (i + 1 < n && u(rng) < 0.7) {
      p(i) = std::polar(0.2 + 0.75 * u(rng), 0.1 + 2.9 * u(rng));
      p(i + 1) = std::conj(p(i));
      i += 2;
    } else {
      p(i++) = 1.8 * u(rng) - 0.9;
    }
  }
  return p;
}

}  // namespace

TEST_CASE("pole placement: requested poles are realised on random observable pairs up to n = 12",
          "[pole_placement]") {
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    CAPTURE(seed);
    std::mt19937_64 rng(seed);
    const Eigen::Index n = 1 + Eigen::Index(seed % 12);
    const MatrixXd A = sfd::test::random_matrix(rng, n, n), c = sfd::test::random_matrix(rng, 1, n);
    const auto poles = random_poles(rng, n);
    const auto r = sfd::place_observer_poles(A, c, poles);
    CAPTURE(r.max_pole_error, r.message);
    CHECK(r.status == sfd::PlacementStatus::Placed);
    // Limited by the eigenvalue condition of A − L c, not the method: the worst of the 200 is
    // seed 167 (n = 12), 1.6e-5 under Clang 14; the others stay below 1.5e-7.
    CHECK(r.max_pole_error <= 1e-4);
    CHECK(r.L.rows() == n);
  }
}

TEST_CASE("pole placement: an unobservable pair is reported, not placed", "[pole_placement][errors]") {
  MatrixXd A(3, 3);
  A << 0.5, 0, 0, 0, 0.7, 0, 0, 0, 0.2;  // the third mode never reaches c
  MatrixXd c(1, 3);
  c << 1, 1, 0;
  Eigen::VectorXcd p(3);
  p << 0.1, 0.2, 0.3;
  const auto r = sfd::place_observer_poles(A, c, p);
  CHECK(r.status == sfd::PlacementStatus::NotObservable);
  CHECK(r.L.size() == 0);
  CHECK_FALSE(sfd::is_observable(A, c));
  c(0, 2) = 1;
  CHECK(sfd::is_observable(A, c));
  Eigen::VectorXcd bad(3);
  bad << std::complex<double>(0.1, 0.2), 0.2, 0.3;  // no conjugate
  CHECK_THROWS_WITH(sfd::place_observer_poles(A, c, bad), Catch::Contains("has no conjugate in the set"));
  CHECK_THROWS_WITH(sfd::place_observer_poles(A, c, p.head(2)), "poles: expected 3 poles, got 2");
}

TEST_CASE("pole placement: the paper's closed-loop poles give back the paper's residual filter", "[pole_placement]") {
  const auto model = sfd::nominal_model(sfd::paper::plant());
  const auto paper = sfd::paper::gains<double, sfd::Dynamic, sfd::Dynamic, sfd::Dynamic>();
  const auto e = sfd::error_dynamics(model, paper);
  Eigen::EigenSolver<MatrixXd> es(e.A, false);
  // Another K3, the same poles: K2, K4 differ but Ã has the paper's spectrum.
  const MatrixXd K3 = sfd::choose_K3(model, paper.K1, 7);
  const auto g = sfd::gains_from_poles(model, paper.K1, K3, es.eigenvalues());
  REQUIRE(g.placement.status == sfd::PlacementStatus::Placed);
  const auto e2 = sfd::error_dynamics(model, g.gains);
  Eigen::EigenSolver<MatrixXd> es2(e2.A, false);
  // Each pole of the paper's Ã is one of the new Ã: σmin(Ã₂ − λI) vanishes.
  for (Eigen::Index i = 0; i < es.eigenvalues().size(); ++i) {
    const Eigen::MatrixXcd shifted = e2.A.cast<std::complex<double>>() -
                                     es.eigenvalues()(i) * Eigen::MatrixXcd::Identity(e2.A.rows(), e2.A.cols());
    CHECK(Eigen::JacobiSVD<Eigen::MatrixXcd>(shifted).singularValues().minCoeff() <= 1e-8);
  }
}
