#include "sfd/design/observer_design.hpp"

#include <catch2/catch.hpp>

#include "sfd/paper_example.hpp"
#include "../test_support.hpp"

using sfd::FrequencyBand;
using sfd::MatrixXd;
using sfd::design::DesignMethod;
using sfd::design::DesignOptions;
using sfd::design::DesignStatus;

namespace {

DesignOptions paper_options(DesignMethod method) {
  DesignOptions o;
  o.method = method;
  o.frequencies = {20.0, 6.0};
  o.fault_band = {0.0, 1.0};
  o.rho_max = 0.999;
  o.starts = 2;
  return o;
}

/// A random one-output sandwich plant of docs/method.md §1 with stable blocks of sizes 2–4.
sfd::DynamicModel random_model(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  return sfd::nominal_model(sfd::test::random_plant(rng, 2 + seed % 3, 2 + (seed / 3) % 3, 1, 1, 2, 2));
}

}  // namespace

TEST_CASE("design: both methods reach J* on the paper example", "[design][paper]") {
  const auto model = sfd::nominal_model(sfd::paper::plant());
  for (auto method : {DesignMethod::PoleSpace, DesignMethod::GainSpace, DesignMethod::GainGradient}) {
    CAPTURE(sfd::design::to_string(method));
    const auto r = sfd::design::design_observer(model, 0.01, paper_options(method));
    CAPTURE(r.ratio, r.index.J, r.limit.value, r.spectral_radius, r.message);
    CHECK(r.method == method);
    CHECK(r.ratio <= 1.0001);
    CHECK(r.ratio >= 1 - 1e-9);  // J* is a bound
    CHECK(r.spectral_radius <= 0.999);
    CHECK(r.limit.value == Approx(11.466753).epsilon(1e-7));
    CHECK(r.gains.K1.isApprox(sfd::zero_assignment_K1({20.0, 6.0}, 0.01)));
    CHECK(r.evaluations > 0);
    // The result's figures are the certified ones of its gains.
    const auto check = sfd::performance_index(model, r.gains, FrequencyBand::full(0.01), FrequencyBand{0, 1}, 0.01);
    CHECK(check.J == Approx(r.index.J).epsilon(1e-12));
  }
}

TEST_CASE("design: the same seed gives the same design", "[design]") {
  const auto model = sfd::nominal_model(sfd::paper::plant());
  for (auto method : {DesignMethod::PoleSpace, DesignMethod::GainSpace, DesignMethod::GainGradient}) {
    auto o = paper_options(method);
    o.starts = 1;
    const auto a = sfd::design::design_observer(model, 0.01, o);
    const auto b = sfd::design::design_observer(model, 0.01, o);
    CHECK(a.gains.K2 == b.gains.K2);
    CHECK(a.gains.K3 == b.gains.K3);
    CHECK(a.gains.K4 == b.gains.K4);
    CHECK(a.evaluations == b.evaluations);
  }
}

TEST_CASE("design: pole space reaches the bound on 20 random sandwich systems, feasible down to rho_max 0.85",
          "[design][random]") {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    CAPTURE(seed);
    const auto model = random_model(seed);
    for (double rho_max : {0.999, 0.85}) {
      CAPTURE(rho_max);
      DesignOptions o;
      o.frequencies = {8.0 + double(seed % 5), 30.0};
      o.fault_band = {0.0, 1.0};
      o.rho_max = rho_max;
      o.starts = rho_max > 0.99 ? 8 : 2;  // the bound needs several starts; feasibility needs none
      o.seed = seed;
      const auto r = sfd::design::design_observer(model, 0.01, o);
      CAPTURE(r.ratio, sfd::design::to_string(r.status), r.message);
      CHECK(r.status != DesignStatus::Infeasible);
      CHECK(r.status != DesignStatus::Failed);
      CHECK(r.spectral_radius <= rho_max * (1 + 1e-9));
      if (rho_max > 0.99) CHECK(r.ratio <= 1.001);
    }
  }
}

TEST_CASE("design: the gain-space gradient search reaches the bound on 20 random one-output plants",
          "[design][random]") {
  int reached = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    CAPTURE(seed);
    DesignOptions o;
    o.method = DesignMethod::GainGradient;
    o.frequencies = {8.0 + double(seed % 5), 30.0};
    o.fault_band = {0.0, 1.0};
    o.seed = seed;
    const auto r = sfd::design::design_observer(random_model(seed), 0.01, o);
    CAPTURE(r.ratio, sfd::design::to_string(r.status), r.message);
    CHECK(r.spectral_radius <= 0.999 * (1 + 1e-9));
    CHECK(r.ratio >= 1 - 1e-9);
    reached += r.ratio <= 1.001;
  }
  CHECK(reached == 20);
}

TEST_CASE("design: for two outputs the gradient search finds a lower certified J than COBYLA from the same starts",
          "[design][random]") {
  for (std::uint64_t seed : {3u, 9u}) {
    CAPTURE(seed);
    std::mt19937_64 rng(seed);
    const auto model = sfd::nominal_model(sfd::test::random_plant(rng, 2 + seed % 3, 2 + (seed / 3) % 3, 1, 2, 2, 2));
    DesignOptions o;
    o.frequencies = {8.0 + double(seed % 5), 30.0};
    o.fault_band = {0.0, 1.0};
    o.seed = seed;
    o.starts = 2;
    o.notches = sfd::design::NotchReach::OneCombination;  // as measured for the README (every output's: docs/method.md §4.2)
    o.method = DesignMethod::GainSpace;
    const auto cobyla = sfd::design::design_observer(model, 0.01, o);
    o.method = DesignMethod::GainGradient;
    const auto gradient = sfd::design::design_observer(model, 0.01, o);
    CAPTURE(cobyla.index.J, gradient.index.J, gradient.message);
    REQUIRE(gradient.gains.K2.cols() == 2);
    CHECK(gradient.method == DesignMethod::GainGradient);
    CHECK(gradient.index.hinf.certified);
    CHECK(gradient.index.hminus.certified);
    CHECK(gradient.spectral_radius <= 0.999 * (1 + 1e-9));
    CHECK(gradient.index.J < cobyla.index.J);
    CHECK(gradient.evaluations < cobyla.evaluations);
  }
}

TEST_CASE("design: bad input is an error that names the problem", "[design][errors]") {
  const auto model = sfd::nominal_model(sfd::paper::plant());
  auto o = paper_options(DesignMethod::PoleSpace);
  auto with = [&](auto change) {
    auto p = o;
    change(p);
    return p;
  };
  using sfd::design::design_observer;
  CHECK_THROWS_WITH(design_observer(model, 0.01, with([](auto& p) { p.rho_max = 1.0; })),
                    "rho_max: must lie in (0, 1), got 1");
  CHECK_THROWS_WITH(design_observer(model, 0.01, with([](auto& p) { p.rho_max = 0.0; })),
                    "rho_max: must lie in (0, 1), got 0");
  CHECK_THROWS_WITH(design_observer(model, 0.01, with([](auto& p) { p.max_evaluations = 0; })),
                    "max_evaluations: must be >= 1, got 0");
  CHECK_THROWS_WITH(design_observer(model, 0.01, with([](auto& p) { p.fault_band = {2.0, 1.0}; })),
                    "fault_band: is empty: high (1) < low (2)");
  CHECK_THROWS_WITH(design_observer(model, 0.01, with([](auto& p) { p.fault_band = {0.0, 8.0}; })),
                    Catch::StartsWith("fault_band: [0, 8] rad/s contains the frequency 6 rad/s"));
  CHECK_THROWS_WITH(design_observer(model, 0.01, with([](auto& p) { p.frequencies.clear(); })),
                    "frequencies: no frequency to assign (give at least one)");
  auto plant = sfd::paper::plant<double, sfd::DynamicDims>();
  plant.B22.setZero();  // L1 then never reaches y: (Al, C) unobservable
  CHECK_THROWS_WITH(design_observer(sfd::nominal_model(plant), 0.01, o), Catch::StartsWith("plant: (Al, C) is not observable"));
}

TEST_CASE("design: a stop flag ends the design cleanly with the best so far", "[design]") {
  const auto model = sfd::nominal_model(sfd::paper::plant());
  auto o = paper_options(DesignMethod::GainSpace);
  std::atomic<bool> stop{false};
  o.stop = &stop;
  int calls = 0;
  o.progress = [&](const sfd::design::DesignProgress& p) {
    ++calls;
    if (p.evaluations >= 50) stop = true;
  };
  const auto r = sfd::design::design_observer(model, 0.01, o);
  CHECK(r.status == DesignStatus::ForcedStop);
  // The first design to run is the one at the lowest margin of rho_ladder (0.99).
  CHECK(r.message == "stopped during start 1 of 2 at rho_max = 0.99; the best design found so far is kept");
  CHECK(r.evaluations <= 60);
  CHECK(calls >= 50);
  CHECK(r.spectral_radius <= 0.999);  // what it kept is feasible
}

TEST_CASE("design: a stop after the first start reports the stop and keeps that start's design", "[design]") {
  const auto model = sfd::nominal_model(sfd::paper::plant());
  auto o = paper_options(DesignMethod::PoleSpace);
  o.starts = 5;
  std::atomic<bool> stop{false};
  o.stop = &stop;
  o.progress = [&](const sfd::design::DesignProgress& p) {
    if (p.start == 2) stop = true;
  };
  const auto r = sfd::design::design_observer(model, 0.01, o);
  CHECK(r.status == DesignStatus::ForcedStop);
  CHECK(r.best_start == 1);
  CHECK(r.ratio <= 1.001);
}

TEST_CASE("design: J* is reported as a bound only where it is one, with the reason elsewhere", "[design][bound]") {
  const auto model = sfd::nominal_model(sfd::paper::plant());
  // The paper's problem: one output, fault band inside the disturbance band.
  auto o = paper_options(DesignMethod::PoleSpace);
  o.starts = 1;
  const auto bounded = sfd::design::design_observer(model, 0.01, o);
  CHECK(bounded.no_bound.empty());
  CHECK(bounded.index.hinf.certified);
  CHECK(bounded.index.hminus.certified);
  CHECK(bounded.limit.certified);
  CHECK(bounded.ratio >= 1 - 1e-9);
  // A disturbance band that leaves the fault band out: J can fall below J*,
  // so there is no ratio, a reason, and a warning.
  o.disturbance_band = sfd::FrequencyBand{30, 100};
  const auto outside = sfd::design::design_observer(model, 0.01, o);
  CAPTURE(outside.index.J, outside.limit.value);
  CHECK(std::isnan(outside.ratio));
  CHECK_THAT(outside.no_bound, Catch::Contains("not inside the disturbance band"));
  REQUIRE_FALSE(outside.warnings.empty());
  CHECK_THAT(outside.warnings.front(), Catch::Contains("does not cover the fault band"));
  // The assigned 20 rad/s on the band's edge: the search presses the poles to ρmax and
  // the placement lands a hair outside; pulled back in, the design is feasible.
  o.disturbance_band = sfd::FrequencyBand{10, 20};
  const auto edge = sfd::design::design_observer(model, 0.01, o);
  CAPTURE(edge.message);
  REQUIRE(edge.gains.K4.size() > 0);
  CHECK(edge.spectral_radius <= o.rho_max * (1 + 1e-9));
  CHECK(std::isnan(edge.ratio));
  // Two outputs: no bound for any band.
  std::mt19937_64 rng(5);
  const auto two = sfd::nominal_model(sfd::test::random_plant(rng, 2, 2, 1, 2, 2, 2));
  DesignOptions o2;
  o2.frequencies = {20.0};
  o2.starts = 1;
  o2.max_evaluations = 300;
  const auto r2 = sfd::design::design_observer(two, 0.01, o2);
  CHECK(std::isnan(r2.ratio));
  CHECK_THAT(r2.no_bound, Catch::Contains("one output only; this plant has 2"));
  CHECK(r2.index.hinf.certified);
  CHECK(r2.index.hminus.certified);
}

TEST_CASE("design: a certified J below a certified J* for one output is an internal error", "[design][bound]") {
  sfd::PerformanceIndex index;
  index.J = 0.5;
  index.hinf.certified = index.hminus.certified = true;
  sfd::BandExtremum limit;
  limit.value = 1.0;
  limit.certified = true;
  CHECK_THROWS_WITH(sfd::bound_ratio(index, limit, ""), Catch::StartsWith("internal error: certified J/J* = 0.5 < 1"));
  CHECK(std::isnan(sfd::bound_ratio(index, limit, "no bound here")));
  limit.certified = false;  // a sweep's J* proves nothing either way
  CHECK(sfd::bound_ratio(index, limit, "") == 0.5);
  index.J = 1.0 - 1e-10;  // within the certificates' tolerance
  limit.certified = true;
  CHECK(sfd::bound_ratio(index, limit, "") == Approx(1.0));
}
