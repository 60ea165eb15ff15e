#include "sfd/any_nonlinearity.hpp"

#include <random>
#include <string>

#include <catch2/catch.hpp>

#include "test_support.hpp"

namespace {

/// Steps the held type itself and the run-time wrapper side by side: the same bits.
template <typename N>
void same_as_held(const typename N::Params& params, const std::string& name) {
  CAPTURE(name);
  N direct(params);
  sfd::AnyNonlinearity<double> any{sfd::AnyNonlinearityParams<double>(params)};
  CHECK(any.params().type_name() == name);
  CHECK(any.params().suggested_mu_l() == params.suggested_mu_l());
  REQUIRE(any.params().template get_if<typename N::Params>());
  std::mt19937_64 rng(11);
  const sfd::test::Uniform u{-1, 1};
  double x = 0;
  int branches = 0;
  for (int k = 0; k < 3000; ++k) {
    x = 0.95 * x + 0.1 * u(rng);
    const auto a = direct.step(x);
    const auto b = any.step(x);
    CHECK(a.v == b.v);
    CHECK(a.branch == b.branch);
    branches |= 1 << b.branch;
    if (k == 1500) {
      direct.reset();
      any.reset();
    }
  }
  // More than one branch was taken (tanh has only branch 0).
  if (name != "tanh_saturation") CHECK((branches & (branches - 1)) != 0);
}

}  // namespace

TEST_CASE("any nonlinearity: each type through the run-time wrapper gives that type's numbers", "[nonlinearity]") {
  same_as_held<sfd::Backlash<double>>({0.8, 0.7, 0.05, 0.03, 0.0}, "backlash");
  same_as_held<sfd::DeadZone<double>>({0.1, 0.05, 0.9, 0.7}, "dead_zone");
  same_as_held<sfd::Saturation<double>>({-0.2, 0.25, 0.8}, "saturation");
  same_as_held<sfd::TanhSaturation<double>>({-0.2, 0.25, 0.8}, "tanh_saturation");
  sfd::PrandtlIshlinskiiParams<double> h;
  h.p0 = 0.1;
  h.radii = Eigen::Vector3d(0.02, 0.05, 0.1);
  h.weights = Eigen::Vector3d(0.3, 0.25, 0.15);
  h.initial = Eigen::Vector3d::Zero();
  same_as_held<sfd::PrandtlIshlinskii<double>>(h, "prandtl_ishlinskii");
}

TEST_CASE("any nonlinearity: bad parameters of the held type are refused with its field", "[nonlinearity]") {
  const sfd::AnyNonlinearityParams<double> bad(sfd::SaturationParams<double>{1, 0, 1});
  CHECK_THROWS_WITH(sfd::AnyNonlinearity<double>(bad), "saturation.upper: must be > lower, got 0");
  CHECK(sfd::AnyNonlinearityParams<double>().type_name() == std::string("backlash"));
}

static_assert(sfd::is_nonlinearity<sfd::Backlash<float>>::value);
static_assert(sfd::is_nonlinearity<sfd::DeadZone<float>>::value);
static_assert(sfd::is_nonlinearity<sfd::Saturation<double>>::value);
static_assert(sfd::is_nonlinearity<sfd::TanhSaturation<double>>::value);
static_assert(sfd::is_nonlinearity<sfd::PrandtlIshlinskii<float, 3>>::value);
static_assert(sfd::is_nonlinearity<sfd::AnyNonlinearity<double>>::value);
static_assert(!sfd::is_nonlinearity<double>::value);
