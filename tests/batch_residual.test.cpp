#include "sfd/batch_residual.hpp"

#include <random>

#include <catch2/catch.hpp>

#include "sfd/paper_example.hpp"
#include "sfd/plant_simulator.hpp"
#include "test_support.hpp"

using sfd::MatrixXd;
using sfd::VectorXd;

namespace {

using DynObserver = sfd::DynamicObserver<>;

/// u and y of the paper's plant under fault type 1, with output noise.
void paper_signals(int samples, MatrixXd& u, VectorXd& y) {
  namespace P = sfd::paper;
  sfd::PlantSimulator<double, P::Dims> sim(P::plant());
  auto out = sim.make_step();
  sfd::UniformNoise noise(7);
  u.resize(samples, 1);
  y.resize(samples);
  for (int k = 0; k < samples; ++k) {
    const Eigen::Matrix<double, 1, 1> uk{P::input(k)};
    const Eigen::Vector3d d{P::d1(k), P::d2(k), noise(-0.01, 0.01)};
    const Eigen::Vector2d f{P::fault1_actuator(k), P::fault1_sensor(k)};
    sim.step(uk, d, f, out);
    u(k, 0) = uk(0);
    y(k) = out.y(0);
  }
}

double worst_against_observer(const sfd::DynamicModel& model, const sfd::DynamicGains& g,
                              const MatrixXd& u, const VectorXd& y, const VectorXd& r) {
  DynObserver obs(model.Al, model.B, model.C, g);
  double worst = 0;
  for (Eigen::Index k = 0; k < y.size(); ++k)
    worst = std::max(worst, std::abs(r(k) - obs.step(u.row(k).transpose(), y.segment(k, 1))(0)));
  return worst;
}

}  // namespace

TEST_CASE("batch residual: equals the observer, fixed and dynamic sizes", "[batch_residual]") {
  const auto model = sfd::nominal_model(sfd::paper::plant<double, sfd::DynamicDims>());
  MatrixXd u;
  VectorXd y;
  paper_signals(600, u, y);
  std::mt19937_64 rng(3);
  // m = 0 and 4 (the paper's gains; 4 and 8 states: fixed-size path) and m = 10 (14 states: dynamic path).
  for (int m : {0, 4, 10}) {
    CAPTURE(m);
    sfd::DynamicGains g = sfd::paper::gains<double, sfd::Dynamic, sfd::Dynamic, sfd::Dynamic>();
    if (m != 4) {
      g.K1 = m ? sfd::test::random_stable(rng, m, 0.9) : MatrixXd(0, 0);
      g.K2 = sfd::test::random_matrix(rng, m, 1, 0.1);
      g.K3 = sfd::test::random_matrix(rng, 4, m, 0.1);
    }
    const auto kernel = sfd::residual_kernel(model.Al, model.C, g);
    VectorXd r(y.size());
    sfd::residuals(kernel, model.B * u.transpose(), y, r);
    CHECK(worst_against_observer(model, g, u, y, r) <= 1e-12);
  }
}

TEST_CASE("batch residual: a record filtered in pieces is the record filtered at once", "[batch_residual]") {
  const auto model = sfd::nominal_model(sfd::paper::plant<double, sfd::DynamicDims>());
  const auto g = sfd::paper::gains<double, sfd::Dynamic, sfd::Dynamic, sfd::Dynamic>();
  MatrixXd u;
  VectorXd y;
  paper_signals(1000, u, y);
  const auto kernel = sfd::residual_kernel(model.Al, model.C, g);
  const MatrixXd Bu = model.B * u.transpose();
  VectorXd whole(y.size()), pieces(y.size()), state = VectorXd::Zero(kernel.Phi.rows());
  sfd::residuals(kernel, Bu, y, whole);
  for (Eigen::Index at = 0, len = 1; at < y.size(); at += len, len = len * 2 + 1) {
    len = std::min(len, y.size() - at);
    sfd::residuals(kernel, Bu.middleCols(at, len), y.segment(at, len), pieces.segment(at, len), state);
  }
  CHECK(pieces == whole);  // the same operations in the same order: bit for bit
}

TEST_CASE("batch residual: random sizes from 2 to 16 states", "[batch_residual]") {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 30; ++trial) {
    const Eigen::Index n1 = 1 + Eigen::Index(rng() % 4), n2 = 1 + Eigen::Index(rng() % 4), m = Eigen::Index(rng() % 9);
    auto plant = sfd::test::random_plant(rng, n1, n2, 2, 1, 1, 1);
    const auto model = sfd::nominal_model(plant);
    const Eigen::Index n = n1 + n2;
    sfd::DynamicGains g;
    g.K1 = m ? sfd::test::random_stable(rng, m, 0.8) : MatrixXd(0, 0);
    g.K2 = sfd::test::random_matrix(rng, m, 1, 0.2);
    g.K3 = sfd::test::random_matrix(rng, n, m, 0.2);
    g.K4 = sfd::test::random_matrix(rng, n, 1, 0.2);
    const MatrixXd u = sfd::test::random_matrix(rng, 300, 2);
    const VectorXd y = sfd::test::random_matrix(rng, 300, 1);
    const auto kernel = sfd::residual_kernel(model.Al, model.C, g);
    VectorXd r(y.size());
    sfd::residuals(kernel, model.B * u.transpose(), y, r);
    CAPTURE(n, m);
    CHECK(worst_against_observer(model, g, u, y, r) <= 1e-9 * std::max(1.0, r.cwiseAbs().maxCoeff()));
  }
}

TEST_CASE("batch residual: refuses more than one output", "[batch_residual]") {
  MatrixXd Al = MatrixXd::Identity(2, 2) * 0.5, C = MatrixXd::Identity(2, 2);
  const auto g = sfd::DynamicGains::conventional(MatrixXd::Zero(2, 2));
  CHECK_THROWS_WITH(sfd::residual_kernel(Al, C, g), "C: the batch residual is for one output, C has 2 rows");
}
