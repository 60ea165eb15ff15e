#include "sfd/zero_assignment.hpp"

#include <complex>

#include <Eigen/LU>

#include <catch2/catch.hpp>

TEST_CASE("zero assignment: rotation blocks put eigenvalues of K1 at e^{±jωT}", "[zero_assignment]") {
  const double T = 0.01;
  const auto K1 = sfd::zero_assignment_K1({20.0, 6.0}, T);
  REQUIRE(K1.rows() == 4);
  CHECK(K1(0, 0) == Approx(std::cos(0.2)));
  CHECK(K1(0, 1) == Approx(-std::sin(0.2)));
  CHECK(K1(1, 0) == Approx(std::sin(0.2)));
  CHECK(K1(3, 2) == Approx(std::sin(0.06)));
  CHECK(K1.block(0, 2, 2, 2).isZero());
  // det(zI − K1) = 0 at z = e^{jωT}: the zeros the observer needs.
  for (double w : {20.0, 6.0}) {
    const std::complex<double> z = std::polar(1.0, w * T);
    const Eigen::MatrixXcd M = z * Eigen::MatrixXcd::Identity(4, 4) - K1.cast<std::complex<double>>();
    CHECK(std::abs(M.determinant()) < 1e-14);
  }
}

TEST_CASE("zero assignment: ω = 0 and ω = π/T take 1x1 blocks", "[zero_assignment]") {
  const double T = 0.01;
  const auto K1 = sfd::zero_assignment_K1({0.0, 10.0, sfd::pi / T}, T);
  REQUIRE(K1.rows() == 4);
  CHECK(K1(0, 0) == 1.0);
  CHECK(K1(3, 3) == -1.0);
  CHECK(K1(1, 1) == Approx(std::cos(0.1)));
  CHECK(sfd::zero_assignment_order({0.0, 314.1592653589793}, T) == 2);
  CHECK(sfd::zero_assignment_K1({}, T).rows() == 0);
}

TEST_CASE("zero assignment: out-of-range frequencies are rejected", "[zero_assignment][errors]") {
  CHECK_THROWS_WITH(sfd::zero_assignment_K1({20.0, -1.0}, 0.01),
                    Catch::StartsWith("K1_frequencies[1]: must lie in [0, pi/T]"));
  CHECK_THROWS_WITH(sfd::zero_assignment_K1({400.0}, 0.01), Catch::Contains("got 400"));
  CHECK_THROWS_WITH(sfd::zero_assignment_K1({1.0}, 0.0), "sample_time: must be finite and > 0, got 0");
  CHECK_THROWS_AS(sfd::zero_assignment_K1({std::nan("")}, 0.01), sfd::Error);
}
