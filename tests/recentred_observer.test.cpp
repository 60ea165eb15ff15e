#include "sfd/recentred_observer.hpp"

#include <random>

#include <catch2/catch.hpp>

#include "sfd/free_directions.hpp"
#include "sfd_app/config.hpp"
#include "sfd_app/simulation.hpp"
#include "test_support.hpp"

using sfd::MatrixXd;
using sfd::VectorXd;

TEST_CASE("free_directions: the eigenvectors of z = 1, unit columns exactly, none without the pole",
          "[recentred]") {
  std::mt19937_64 rng(41);
  for (int trial = 0; trial < 200; ++trial) {
    const int kind = trial % 4;  // z = 1; a Jordan pair at 1; z = -1; a pair on the circle
    const Eigen::Index n = 3 + trial % 4;
    const MatrixXd A = sfd::test::with_circle_poles(rng, n, kind);
    const auto f = sfd::free_directions(A);
    INFO("trial " << trial << " kind " << kind);
    REQUIRE(f.count() == (kind <= 1 ? 1 : 0));
    if (!f.count()) continue;
    CHECK((A * f.V - f.V).cwiseAbs().maxCoeff() <= 1e-9 * f.V.cwiseAbs().maxCoeff());
    CHECK((f.W * f.V - MatrixXd::Identity(1, 1)).cwiseAbs().maxCoeff() <= 1e-12);
  }
  // Separate integrators (an angle integrating a speed, and a second axis) come out as
  // the unit vectors themselves, exactly; a Jordan pair has one eigenvector.
  MatrixXd A(4, 4);
  A << 0.9, 0, 0, 0,  //
      0.002, 1, 0, 0,  //
      0.3, 0, 0.5, 0,  //
      0, 0, 0.01, 1;
  const auto two = sfd::free_directions(A);
  REQUIRE(two.count() == 2);
  MatrixXd unit = MatrixXd::Zero(4, 2);
  unit(1, 0) = unit(3, 1) = 1;
  CHECK(two.V == unit);
  CHECK(two.W == MatrixXd(unit.transpose()));
  CHECK(sfd::free_directions(sfd::test::random_stable(rng, 5, 0.95)).count() == 0);
}

namespace {

struct DriftingRun {
  sfd::app::Config config;
  sfd::app::SimulationRun run;
  double threshold = 0;
};

/// The firmware test's drifting plant (tests/firmware/integrator.json): |y| runs to
/// ~1700 thresholds in 2000 samples.
DriftingRun drifting_run() {
  DriftingRun d{sfd::app::load_config(std::filesystem::path(SFD_SOURCE_DIR) / "tests/firmware/integrator.json"), {}, 0};
  const auto& scenario = d.config.scenarios.at(0);
  d.run = sfd::app::simulate(d.config, scenario, d.config.noise_seed);
  d.threshold = sfd::app::observer_thresholds(d.config, scenario, d.config.noise_seed).at(0);
  return d;
}

}  // namespace

TEST_CASE("RecentredObserver: the same residuals as the observer, with a float error that does not grow with |y|",
          "[recentred]") {
  const DriftingRun d = drifting_run();
  const auto model = sfd::nominal_model(d.config.plant);
  const auto& g = d.config.observers.at(0).gains;
  const auto f = sfd::free_directions(model.Al);
  REQUIRE(f.count() == 1);
  using Double = sfd::RecentredObserver<double, sfd::DynamicObserverDims, sfd::Dynamic>;
  using Float = sfd::RecentredObserver<float, sfd::DynamicObserverDims, sfd::Dynamic>;
  const auto cast = [](const MatrixXd& M) { return Eigen::MatrixXf(M.cast<float>()); };
  const auto rounded = [](const MatrixXd& M) { return MatrixXd(M.cast<float>().cast<double>()); };
  const sfd::ObserverGains<float, sfd::Dynamic, sfd::Dynamic, sfd::Dynamic> gf{cast(g.K1), cast(g.K2), cast(g.K3),
                                                                               cast(g.K4)};
  const sfd::DynamicGains gr{rounded(g.K1), rounded(g.K2), rounded(g.K3), rounded(g.K4)};

  // Exact identity in double: re-centring changes no residual beyond rounding.
  sfd::DynamicObserver<> plain(model, g);
  auto recentred = Double::create(model.Al, model.B, model.C, g, f.V, f.W);
  REQUIRE(recentred);
  // Float: both forms against double on the same float-rounded data.
  sfd::DynamicObserver<> reference(rounded(model.Al), rounded(model.B), rounded(model.C), gr);
  sfd::DynamicObserver<float> plain_float(cast(model.Al), cast(model.B), cast(model.C), gf);
  auto recentred_float = Float::create(cast(model.Al), cast(model.B), cast(model.C), gf, cast(f.V), cast(f.W));
  REQUIRE(recentred_float);

  double identity = 0, max_r = 0, max_y = 0, err_plain = 0, err_recentred = 0;
  for (Eigen::Index k = 0; k < d.run.u.rows(); ++k) {
    const VectorXd u = d.run.u.row(k).transpose(), y = d.run.y.row(k).transpose();
    const VectorXd r = plain.step(u, y);
    identity = std::max(identity, (recentred->step(u, y) - r).cwiseAbs().maxCoeff());
    max_r = std::max(max_r, r.cwiseAbs().maxCoeff());
    const VectorXd uf = rounded(u), yf = rounded(y);
    max_y = std::max(max_y, yf.cwiseAbs().maxCoeff());
    const VectorXd rr = reference.step(uf, yf);
    err_plain = std::max(err_plain, (plain_float.step(uf.cast<float>(), yf.cast<float>()).cast<double>() - rr)
                                        .cwiseAbs().maxCoeff());
    err_recentred = std::max(err_recentred, (recentred_float->step(uf.cast<float>(), yf.cast<float>()).cast<double>() - rr)
                                                .cwiseAbs().maxCoeff());
  }
  INFO("|y| up to " << max_y / d.threshold << " thresholds; float error plain " << err_plain / d.threshold
                    << ", re-centred " << err_recentred / d.threshold << " of the threshold " << d.threshold);
  CHECK(max_y > 1000 * d.threshold);
  CHECK(identity <= 1e-9 * max_r);
  CHECK(err_recentred <= 1e-3 * d.threshold);
  CHECK(err_plain > 5 * err_recentred);
  // The drift went into the offset: the estimate keeps no component along V.
  CHECK(std::abs(f.W.cast<float>().row(0).dot(recentred_float->state_estimate())) < 1e-6 * max_y);
  CHECK(std::abs(recentred_float->offset()(0) - max_y) < 0.01 * max_y);
}

TEST_CASE("RecentredObserver: refuses directions that are not free, or a W that is no left inverse",
          "[recentred]") {
  using Dims = sfd::paper::Dims;
  const auto model = sfd::nominal_model(sfd::paper::plant<double, Dims>());
  using R = sfd::RecentredObserver<double, sfd::ObserverDims<4, 1, 1, 4>, 1>;
  const sfd::Vector<double, 4> v(0, 0, 0, 1);
  sfd::Problem why;
  CHECK_FALSE(R::create(model.Al, model.B, model.C, sfd::paper::gains(), v, v.transpose(), &why));
  CHECK(std::string(why.field) == "V");
  MatrixXd Al = model.Al;
  Al.col(3) = v;  // the second block's output integrates: e_4 is free
  CHECK(R::create(Al, model.B, model.C, sfd::paper::gains(), v, v.transpose(), &why));
  CHECK_FALSE(R::create(Al, model.B, model.C, sfd::paper::gains(), v, 2 * v.transpose(), &why));
  CHECK(std::string(why.field) == "W");
  // With no free direction it is the observer itself.
  using None = sfd::RecentredObserver<double, sfd::ObserverDims<4, 1, 1, 4>, 0>;
  auto none = None::create(model.Al, model.B, model.C, sfd::paper::gains(), sfd::Matrix<double, 4, 0>(),
                           sfd::Matrix<double, 0, 4>());
  REQUIRE(none);
  sfd::ObserverFor<double, Dims, 4> obs(model, sfd::paper::gains());
  for (int k = 0; k < 300; ++k) {
    const sfd::Vector<double, 1> u(sfd::paper::input(k)), y(0.1 * std::sin(0.3 * k));
    CHECK(none->step(u, y)(0) == obs.step(u, y)(0));
  }
}
