#include "sfd/discretize.hpp"

#include <cmath>
#include <random>

#include <catch2/catch.hpp>

#include "test_support.hpp"

#include <Eigen/Eigenvalues>

namespace {

/// x(T) of x' = A x + B u from x(0) = x0 with u held at u0, by classical
/// Runge–Kutta with `steps` steps: the slow, obvious truth.
sfd::VectorXd integrate(const sfd::MatrixXd& A, const sfd::MatrixXd& B, sfd::VectorXd x, const sfd::VectorXd& u,
                        double T, int steps) {
  const double h = T / steps;
  auto f = [&](const sfd::VectorXd& v) -> sfd::VectorXd { return A * v + B * u; };
  for (int i = 0; i < steps; ++i) {
    const sfd::VectorXd k1 = f(x), k2 = f(x + h / 2 * k1), k3 = f(x + h / 2 * k2), k4 = f(x + h * k3);
    x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return x;
}

}  // namespace

TEST_CASE("discretize: closed forms of first-order, integrator and oscillator blocks", "[discretize]") {
  const double T = 0.1;
  {
    sfd::MatrixXd A(1, 1), B(1, 1);
    A << -3;
    B << 2;
    const auto d = sfd::zero_order_hold(A, B, T);
    CHECK(d.A(0, 0) == Approx(std::exp(-0.3)).epsilon(1e-15));
    CHECK(d.B(0, 0) == Approx(2 * (1 - std::exp(-0.3)) / 3).epsilon(1e-14));
  }
  {
    sfd::MatrixXd A(2, 2), B(2, 1);
    A << 0, 1, 0, 0;
    B << 0, 1;
    const auto d = sfd::zero_order_hold(A, B, T);
    CHECK((d.A - (sfd::MatrixXd(2, 2) << 1, T, 0, 1).finished()).norm() < 1e-15);
    CHECK((d.B - (sfd::MatrixXd(2, 1) << T * T / 2, T).finished()).norm() < 1e-15);
  }
  {
    const double w = 40;  // ‖A T‖ = 4: the scaling and squaring is exercised
    sfd::MatrixXd A(2, 2), B(2, 1);
    A << 0, w, -w, 0;
    B << 0, 1;
    const auto d = sfd::zero_order_hold(A, B, T);
    const double c = std::cos(w * T), s = std::sin(w * T);
    CHECK((d.A - (sfd::MatrixXd(2, 2) << c, s, -s, c).finished()).norm() < 1e-14);
    CHECK((d.B - (sfd::MatrixXd(2, 1) << (1 - c) / w, s / w).finished()).norm() < 1e-15);
  }
}

TEST_CASE("discretize: random blocks against Runge-Kutta and the eigen-decomposition", "[discretize]") {
  std::mt19937_64 rng(42);
  const sfd::test::Uniform uni{-1, 1};
  for (int trial = 0; trial < 40; ++trial) {
    CAPTURE(trial);
    const Eigen::Index n = 1 + trial % 5, m = 1 + trial % 3;
    const double scale = trial < 20 ? 3.0 : 60.0;  // ‖A T‖ up to about 30
    sfd::MatrixXd A(n, n), B(n, m);
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < n; ++j) A(i, j) = scale * uni(rng);
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < m; ++j) B(i, j) = uni(rng);
    const double T = 0.05;
    const auto d = sfd::zero_order_hold(A, B, T);
    const double size = std::max(1.0, d.A.norm());
    if (trial < 20) {
      // Columns of Ad: the free response from each unit state; Bd: the response to each unit input.
      for (Eigen::Index j = 0; j < n; ++j)
        CHECK((integrate(A, B, sfd::VectorXd::Unit(n, j), sfd::VectorXd::Zero(m), T, 2000) - d.A.col(j)).norm() <
              1e-11 * size);
      for (Eigen::Index j = 0; j < m; ++j)
        CHECK((integrate(A, B, sfd::VectorXd::Zero(n), sfd::VectorXd::Unit(m, j), T, 2000) - d.B.col(j)).norm() <
              1e-11 * size);
    } else {
      // e^{AT} = V e^{ΛT} V⁻¹ for a diagonalisable A.
      Eigen::EigenSolver<sfd::MatrixXd> es(A);
      const Eigen::MatrixXcd V = es.eigenvectors();
      const Eigen::VectorXcd l = es.eigenvalues();
      const Eigen::MatrixXcd E = V * (l * T).array().exp().matrix().asDiagonal() * V.inverse();
      const double cond = V.norm() * V.inverse().norm();
      CHECK((E.real() - d.A).norm() < 1e-13 * cond * std::max(1.0, E.norm()));
    }
  }
}

TEST_CASE("discretize: bad input is an error naming the field", "[discretize]") {
  const sfd::MatrixXd A = sfd::MatrixXd::Identity(2, 2), B = sfd::MatrixXd::Ones(2, 1);
  CHECK_THROWS_WITH(sfd::zero_order_hold(sfd::MatrixXd::Ones(2, 3), B, 0.1), Catch::Contains("A: expected a 2x2 matrix, got 2x3"));
  CHECK_THROWS_WITH(sfd::zero_order_hold(A, sfd::MatrixXd::Ones(3, 1), 0.1), Catch::Contains("B: expected a 2x1 matrix, got 3x1"));
  CHECK_THROWS_WITH(sfd::zero_order_hold(A, B, 0.0), Catch::Contains("sample_time"));
  sfd::MatrixXd bad = A;
  bad(1, 0) = std::nan("");
  CHECK_THROWS_WITH(sfd::zero_order_hold(bad, B, 0.1), Catch::Contains("A"));
  CHECK_THROWS_WITH(sfd::zero_order_hold(1e3 * A, B, 1.0), Catch::Contains("A: sampled"));  // e^1000 overflows
}
