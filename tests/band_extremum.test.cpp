#include "sfd/band_extremum.hpp"

#include <limits>

#include <catch2/catch.hpp>

#include "sfd/frequency_response.hpp"
#include "sfd/indices.hpp"

using sfd::FrequencyBand;

TEST_CASE("band extremum: +inf on the grid is reported where it is (a pole on the circle)", "[indices]") {
  // The grid of [0, 10] with 11 uniform points has 4 at index 4; f is +inf there only.
  const FrequencyBand band{0, 10};
  const auto r = sfd::band_extremum([](double w) { return w == 4.0 ? std::numeric_limits<double>::infinity() : 1.0; },
                                    band, +1, {}, 11);
  CHECK(r.status == sfd::ExtremumStatus::Infinite);
  CHECK(std::isinf(r.value));
  CHECK(r.omega == 4.0);
  // An integrator's pole at z = 1 (ω = 0) in a plant channel: +inf at ω = 0, no crash.
  const sfd::StateSpace<double> integrator{sfd::MatrixXd::Ones(1, 1), sfd::MatrixXd::Ones(1, 1),
                                           sfd::MatrixXd::Ones(1, 1), sfd::MatrixXd::Zero(1, 1), 0.01};
  sfd::FrequencyResponse fr(integrator);
  const auto i = sfd::band_extremum([&](double w) { return fr.frobenius_norm(w); }, FrequencyBand{0, 1}, +1,
                                    sfd::Poles(integrator.A).frequencies(0.01), 16);
  CHECK(i.status == sfd::ExtremumStatus::Infinite);
  CHECK(i.omega == 0.0);
}
