// Designs on the plants a positioning drive looks like: an integrator in the
// model (a motor's free angle), several sensors.

#include <catch2/catch.hpp>

#include "sfd/design/detection_design.hpp"
#include "sfd/design/observer_design.hpp"
#include "sfd/error_dynamics.hpp"
#include "sfd/frequency_response.hpp"
#include "sfd/noise.hpp"
#include "sfd/plant_simulator.hpp"
#include "../test_support.hpp"

using sfd::DetectionRecord;
using sfd::MatrixXd;
using sfd::design::DesignStatus;

namespace {

constexpr double kT = 0.001;  // [s]

/// A random sandwich plant whose first block has a pole at z = 1.
sfd::SandwichPlant<double, sfd::DynamicDims> integrating_drive(std::mt19937_64& rng, Eigen::Index outputs) {
  auto plant = sfd::test::random_plant(rng, 3, 2, 1, outputs, 2, 2);
  plant.A11 = sfd::test::with_circle_poles(rng, 3, 0, kT);
  return plant;
}

/// A run of `plant` under a sine input and small disturbances, with fault 0 on
/// from sample 300 on; r_t by a 5 % target false rate.
DetectionRecord drive_record(const sfd::SandwichPlant<double, sfd::DynamicDims>& plant, std::uint64_t seed) {
  sfd::PlantSimulator<double, sfd::DynamicDims> sim(plant);
  auto out = sim.make_step();
  sfd::UniformNoise noise(seed);
  const int samples = 600;
  DetectionRecord r;
  r.false_rate = 0.05;
  r.transient = 50;
  r.u.resize(samples, 1);
  r.y.resize(samples, plant.p());
  for (int k = 0; k < samples; ++k) {
    const Eigen::VectorXd u = Eigen::VectorXd::Constant(1, 0.5 * std::sin(0.02 * k));
    Eigen::VectorXd d(2), f = Eigen::VectorXd::Zero(2);
    d << 0.05 * std::sin(0.15 * k), noise(-0.01, 0.01);
    if (k >= 300) f(0) = 0.3;
    sim.step(u, d, f, out);
    r.u.row(k) = u.transpose();
    r.y.row(k) = out.y.transpose();
    r.faulty.push_back(k >= 300);
  }
  return r;
}

}  // namespace

TEST_CASE("design: on plants with an integrator J* is finite, every design reaches it, and a looser rho_max is "
          "never worse", "[design][circle_poles]") {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    CAPTURE(seed);
    std::mt19937_64 rng(seed);
    const auto model = sfd::nominal_model(integrating_drive(rng, 1));
    double previous = std::numeric_limits<double>::infinity();
    for (double rho_max : {0.99, 0.995, 0.998, 0.999, 0.9995}) {
      CAPTURE(rho_max);
      sfd::design::DesignOptions o;
      o.frequencies = {40.0 + double(seed)};
      o.rho_max = rho_max;
      o.starts = 4;
      o.seed = seed;
      const auto r = sfd::design::design_observer(model, kT, o);
      CAPTURE(r.message, r.ratio);
      REQUIRE(r.status != DesignStatus::Failed);
      REQUIRE(std::isfinite(r.limit.value));
      CHECK(r.limit.certified);
      CHECK(r.spectral_radius <= rho_max);  // exactly
      CHECK(std::isfinite(r.index.J));
      CHECK(r.ratio <= 1.001);
      CHECK(r.index.J <= previous * (1 + 1e-8));  // the ladder keeps a tighter design unless beaten by 1e-9
      previous = std::min(previous, r.index.J);
    }
  }
}

TEST_CASE("detection: 50 seeded plants with two and three outputs, half with an integrator, start and finish "
          "inside rho_max", "[detection][design][circle_poles]") {
  int finished = 0;
  for (std::uint64_t seed = 1; seed <= 50; ++seed) {
    const Eigen::Index outputs = 2 + Eigen::Index(seed % 2);
    CAPTURE(seed, outputs);
    std::mt19937_64 rng(1000 + seed);
    const auto plant = seed % 4 < 2 ? integrating_drive(rng, outputs)
                                    : sfd::test::random_plant(rng, 3, 2, 1, outputs, 2, 2);
    const auto model = sfd::nominal_model(plant);
    sfd::design::DetectionOptions o;
    o.frequencies = {150.0 + double(seed), 600.0};  // the assigned notches of the J design's defaults
    o.starts = 2;
    o.seed = seed;
    o.max_evaluations = 40;
    o.softness = {0.1};
    o.free_zero_pairs = 0;
    o.threads = 1;
    REQUIRE(o.notches == sfd::design::NotchReach::OneCombination);  // the default, as sfd-design's (C has rank 2 at p = 3)
    const auto r = sfd::design::design_for_detection(model, kT, {drive_record(plant, seed)}, o);
    CAPTURE(r.message);
    CHECK(r.status != DesignStatus::Failed);
    CHECK(r.status != DesignStatus::Infeasible);
    if (r.gains.K4.size() == 0) continue;
    CHECK(r.spectral_radius <= o.rho_max);  // exactly
    CHECK(std::isfinite(r.objective));
    ++finished;
  }
  CHECK(finished == 50);
}

namespace {

/// max over outputs and disturbance columns of |Gd(e^{jωT})| for these gains.
double largest_disturbance_gain(const sfd::DynamicModel& model, const sfd::DynamicGains& g, double omega) {
  const auto gd = sfd::disturbance_channel(sfd::error_dynamics(model, g), kT);
  return sfd::frequency_response_dense(gd, omega).cwiseAbs().maxCoeff();
}

}  // namespace

TEST_CASE("design: with two and three outputs every assigned frequency is nulled in every output and every "
          "disturbance column, and one block per frequency is not enough", "[design][notches]") {
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const Eigen::Index outputs = 2 + Eigen::Index(seed % 2);
    CAPTURE(seed, outputs);
    std::mt19937_64 rng(2000 + seed);
    // The second block as large as the outputs, so that C has full row rank.
    auto plant = sfd::test::random_plant(rng, 3, outputs, 1, outputs, 2, 2);
    if (seed % 4 < 2) plant.A11 = sfd::test::with_circle_poles(rng, 3, 0, kT);
    const auto model = sfd::nominal_model(plant);
    sfd::design::DesignOptions o;
    o.frequencies = {60.0 + double(seed), 400.0};
    o.fault_band = {1e-6, 0.5};
    o.starts = 2;
    o.seed = seed;
    o.max_evaluations = 60;
    const auto every = sfd::design::design_observer(model, kT, o);
    CAPTURE(every.message);
    REQUIRE(every.gains.K4.size() > 0);
    CHECK(every.gains.K1.rows() == 4 * outputs);
    CHECK(every.spectral_radius <= o.rho_max);
    o.notches = sfd::design::NotchReach::OneCombination;
    const auto one = sfd::design::design_observer(model, kT, o);
    REQUIRE(one.gains.K4.size() > 0);
    CHECK(one.gains.K1.rows() == 4);
    for (double w : o.frequencies) {
      CAPTURE(w);
      const double nearby = largest_disturbance_gain(model, every.gains, w / std::sqrt(2.0));
      CHECK(largest_disturbance_gain(model, every.gains, w) <= 1e-9 * nearby);
      // One combination only: some output or column still carries the sinusoid.
      CHECK(largest_disturbance_gain(model, one.gains, w) > 1e-3 * largest_disturbance_gain(model, one.gains, w / std::sqrt(2.0)));
    }
  }
}

TEST_CASE("design: notches in every output on outputs that are linearly dependent are refused with the remedy",
          "[design][notches]") {
  std::mt19937_64 rng(77);
  const auto model = sfd::nominal_model(sfd::test::random_plant(rng, 3, 2, 1, 3, 2, 2));  // C: 3 x 2
  sfd::design::DesignOptions o;
  o.frequencies = {60.0};
  o.starts = 1;
  CHECK_THROWS_WITH(sfd::design::design_observer(model, kT, o),
                    "notches: every-output needs 3 independent outputs, but C has rank 2 (the outputs are linearly "
                    "dependent): give notches \"one-combination\"");
  o.notches = sfd::design::NotchReach::OneCombination;
  CHECK(sfd::design::design_observer(model, kT, o).gains.K1.rows() == 2);
}
