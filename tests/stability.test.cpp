#include "sfd/stability.hpp"

#include <cmath>
#include <limits>

#include <catch2/catch.hpp>

using sfd::MatrixXd;

TEST_CASE("spectral radius: closed forms", "[stability]") {
  MatrixXd R(2, 2);
  R << 0, -0.9, 0.9, 0;  // eigenvalues ±0.9 j
  CHECK(sfd::spectral_radius(R) == Approx(0.9).epsilon(1e-14));
  MatrixXd J(2, 2);
  J << 0.5, 1e3, 0, -0.7;  // triangular
  CHECK(sfd::spectral_radius(J) == Approx(0.7).epsilon(1e-14));
  CHECK(sfd::spectral_radius(MatrixXd(0, 0)) == 0.0);
  MatrixXd bad = MatrixXd::Identity(2, 2);
  bad(0, 1) = std::numeric_limits<double>::infinity();
  CHECK_THROWS_WITH(sfd::spectral_radius(bad), Catch::StartsWith("A: entry (0,1) is not finite"));
}
