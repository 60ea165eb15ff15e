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

TEST_CASE("zero assignment: a block of radius rho puts its zeros at rho e^{±jωT}", "[zero_assignment]") {
  const double T = 0.01;
  // Radius 1 everywhere: the blocks of the assigned frequencies, bit for bit.
  const auto unit = sfd::zero_blocks({20.0, 6.0, 0.0, sfd::pi / T}, T);
  REQUIRE(unit.size() == 4);
  CHECK(unit[2].real);
  CHECK(unit[3].real);
  CHECK((sfd::zero_blocks_K1(unit, T) - sfd::zero_assignment_K1({20.0, 6.0, 0.0, sfd::pi / T}, T))
            .cwiseAbs()
            .maxCoeff() == 0.0);
  const std::vector<sfd::ZeroBlock> blocks{{20.0, 0.5, false}, {0.0, 0.7, true}, {sfd::pi / T, 0.9, true}};
  const auto K1 = sfd::zero_blocks_K1(blocks, T);
  REQUIRE(K1.rows() == 4);
  // Closed form: ρ e^{±jωT} for the pair, ρ and −ρ for the real blocks.
  const std::complex<double> pair = std::polar(0.5, 20.0 * T);
  const Eigen::Matrix2d B = K1.topLeftCorner(2, 2);
  CHECK(std::abs(B.trace() - 2 * pair.real()) < 1e-15);
  CHECK(std::abs(B.determinant() - std::norm(pair)) < 1e-15);
  CHECK(K1(2, 2) == 0.7);
  CHECK(K1(3, 3) == -0.9);
  CHECK(K1.topRightCorner(2, 2).cwiseAbs().maxCoeff() == 0.0);
}
