// The several-output residual recursion against the observer, its adjoint gradient
// against central differences, and the detection objective on ‖r(k)‖ built on them.
#include "sfd/multi_output_residual.hpp"

#include <random>

#include <catch2/catch.hpp>

#include "sfd/detection_objective.hpp"
#include "sfd/error_dynamics.hpp"
#include "sfd/paper_example.hpp"
#include "sfd/stability.hpp"
#include "sfd/zero_assignment.hpp"
#include "test_support.hpp"

using sfd::MatrixXd;
using sfd::VectorXd;

namespace {

/// A random stable observer on a random model with p outputs (m = 2 or 3).
struct OutputCase {
  sfd::DynamicModel model;
  sfd::DynamicGains g;
};

OutputCase random_output_case(std::uint64_t seed, Eigen::Index p) {
  std::mt19937_64 rng(seed);
  const std::vector<double> omegas = seed % 2 ? std::vector<double>{10.0} : std::vector<double>{0.0, 25.0};
  for (;;) {
    OutputCase c{sfd::nominal_model(sfd::test::random_plant(rng, 2, 2, 1 + Eigen::Index(seed % 2), p, 2, 2)), {}};
    c.g.K1 = sfd::zero_assignment_K1(omegas, 0.01);
    const Eigen::Index m = c.g.K1.rows();
    c.g.K1 *= 0.95;  // zeros inside the circle: K1 is then searched as well
    c.g.K2 = sfd::test::random_matrix(rng, m, p, 0.3);
    c.g.K3 = sfd::test::random_matrix(rng, 4, m, 0.3);
    c.g.K4 = sfd::test::random_matrix(rng, 4, p, 0.3);
    if (sfd::spectral_radius(sfd::error_dynamics(c.model, c.g).A) < 0.98) return c;
  }
}

/// Random inputs and outputs, K samples.
std::pair<MatrixXd, MatrixXd> random_signals(std::uint64_t seed, const sfd::DynamicModel& model, Eigen::Index K) {
  std::mt19937_64 rng(seed + 100);
  return {sfd::test::random_matrix(rng, K, model.B.cols()), sfd::test::random_matrix(rng, K, model.C.rows())};
}

/// The gains moved by h along entry i of K1 … K4 (k = 0 … 3).
sfd::DynamicGains moved_gains(sfd::DynamicGains g, int k, Eigen::Index i, double h) {
  (k == 0 ? g.K1 : k == 1 ? g.K2 : k == 2 ? g.K3 : g.K4).data()[i] += h;
  return g;
}

const MatrixXd& gain_part(const sfd::DynamicGains& g, int k) { return k == 0 ? g.K1 : k == 1 ? g.K2 : k == 2 ? g.K3 : g.K4; }

/// Every gain entry's derivative of f against a central difference of step h, to
/// 1e-5 of the gradient's size; returns how many were compared.
template <typename F>
int check_against_differences(const sfd::DynamicGains& g, const sfd::DynamicGains& d, F f, double h) {
  double size = 0;
  for (int k = 0; k < 4; ++k) size = std::max(size, gain_part(d, k).cwiseAbs().maxCoeff());
  REQUIRE(size > 0);
  int compared = 0;
  for (int k = 0; k < 4; ++k)
    for (Eigen::Index i = 0; i < gain_part(g, k).size(); ++i) {
      const double difference = (f(moved_gains(g, k, i, h)) - f(moved_gains(g, k, i, -h))) / (2 * h);
      CAPTURE(k, i, gain_part(d, k).data()[i], difference);
      CHECK(gain_part(d, k).data()[i] == Approx(difference).margin(1e-5 * size));
      ++compared;
    }
  return compared;
}

}  // namespace

TEST_CASE("multi-output residual: the batch recursion equals the observer step by step", "[multi_output]") {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const Eigen::Index p = 1 + Eigen::Index(seed % 3);
    const OutputCase c = random_output_case(seed, p);
    const auto [u, y] = random_signals(seed, c.model, 300);
    MatrixXd R, W;
    sfd::output_residuals(sfd::output_kernel(c.model.Al, c.model.C, c.g), c.model.B * u.transpose(), y.transpose(),
                          R, &W);
    sfd::DynamicObserver<> obs(c.model.Al, c.model.B, c.model.C, c.g);
    double worst = 0;
    for (Eigen::Index k = 0; k < u.rows(); ++k) {
      const VectorXd r = obs.step(u.row(k).transpose(), y.row(k).transpose());
      worst = std::max(worst, (r - R.col(k)).cwiseAbs().maxCoeff());
    }
    CAPTURE(seed, p);
    CHECK(worst <= 1e-12 * std::max(1.0, R.cwiseAbs().maxCoeff()));
    CHECK(W.cols() == u.rows());
  }
}

TEST_CASE("multi-output residual: the adjoint gradient of a loss equals central differences", "[multi_output]") {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const Eigen::Index p = 1 + Eigen::Index(seed % 2);
    const OutputCase c = random_output_case(seed, p);
    const auto [u, y] = random_signals(seed, c.model, 200);
    const MatrixXd Bu = c.model.B * u.transpose(), Y = y.transpose();
    std::mt19937_64 rng(seed);
    const MatrixXd weights = sfd::test::random_matrix(rng, p, Y.cols());
    // L = Σ_k wᵀr(k) + ½‖r(k)‖²: a linear and a quadratic part, λ(k) = w(k) + r(k).
    auto loss = [&](const sfd::DynamicGains& g) {
      MatrixXd R;
      sfd::output_residuals(sfd::output_kernel(c.model.Al, c.model.C, g), Bu, Y, R);
      return (weights.array() * R.array()).sum() + 0.5 * R.squaredNorm();
    };
    const auto k = sfd::output_kernel(c.model.Al, c.model.C, c.g);
    MatrixXd R, W, mu;
    sfd::output_residuals(k, Bu, Y, R, &W);
    sfd::KernelGradient by_kernel;
    by_kernel.reset(k);
    sfd::add_kernel_gradient(k, W, Y, weights + R, by_kernel, mu);
    const auto d = sfd::gains_gradient(by_kernel, c.model.C, c.model.Al.rows());
    CAPTURE(seed, p);
    CHECK(check_against_differences(c.g, d, loss, 1e-6) == int(c.g.K1.size() + c.g.K2.size() + c.g.K3.size() + c.g.K4.size()));
  }
}

namespace {

/// A record of K samples whose second half is faulty (an offset on every
/// output), with a fixed threshold at the median of ‖r‖ of the gains g, or a
/// target false rate set on a fault-free calibration run.
sfd::DetectionRecord offset_record(const OutputCase& c, std::uint64_t seed, Eigen::Index K, bool false_rate) {
  auto [u, y] = random_signals(seed, c.model, K);
  y *= 0.05;
  sfd::DetectionRecord rec;
  rec.u = u;
  rec.y = y;
  rec.transient = 20;
  for (Eigen::Index k = 0; k < K; ++k) {
    const bool faulty = k >= K / 2;
    rec.faulty.push_back(faulty);
    if (faulty) rec.y.row(k).array() += 0.08;
  }
  MatrixXd R;
  sfd::output_residuals(sfd::output_kernel(c.model.Al, c.model.C, c.g), c.model.B * u.transpose(), rec.y.transpose(), R);
  std::vector<double> norms;
  for (Eigen::Index k = 0; k < K; ++k) norms.push_back(R.col(k).norm());
  std::nth_element(norms.begin(), norms.begin() + K / 2, norms.end());
  rec.threshold = norms[std::size_t(K / 2)];
  if (false_rate) {
    auto [uc, yc] = random_signals(seed + 50, c.model, K);
    sfd::DetectionRecord cal;
    cal.u = uc;
    cal.y = 0.05 * yc;
    cal.faulty.assign(std::size_t(K), 0);
    cal.transient = 20;
    rec.false_rate = 0.1;
    rec.calibration = {cal};
  }
  return rec;
}

}  // namespace

TEST_CASE("detection objective on ||r||: its gradient by the gains equals central differences of the objective",
          "[multi_output][detection]") {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const Eigen::Index p = 1 + Eigen::Index(seed % 2);
    const OutputCase c = random_output_case(seed, p);
    for (bool false_rate : {false, true}) {
      const std::vector<sfd::DetectionRecord> records{offset_record(c, seed, 400, false_rate),
                                                      offset_record(c, seed + 7, 300, false)};
      const sfd::DetectionObjective objective(c.model, records, 1.0, 2.0);
      const double soft = 0.2;
      auto at = [&](const sfd::DynamicGains& g) {
        return objective.evaluate(sfd::output_kernel(c.model.Al, c.model.C, g), soft);  // score(): another path
      };
      sfd::KernelGradient by_kernel;
      const auto k = sfd::output_kernel(c.model.Al, c.model.C, c.g);
      const double value = objective.evaluate(k, soft, by_kernel);
      CAPTURE(seed, p, false_rate);
      CHECK(value == Approx(at(c.g)).epsilon(1e-12));
      CHECK(value > 1);  // the rates really are counted
      const auto d = sfd::gains_gradient(by_kernel, c.model.C, c.model.Al.rows());
      CHECK(check_against_differences(c.g, d, at, 1e-7) > 10);
    }
  }
}

TEST_CASE("detection objective on ||r||: for one output it equals the one-output recursion's", "[multi_output][detection]") {
  const auto model = sfd::nominal_model(sfd::paper::plant());
  const auto g = sfd::paper::gains<double, sfd::Dynamic, sfd::Dynamic, sfd::Dynamic>();
  std::vector<sfd::DetectionRecord> records{sfd::test::paper_record(1, 3), sfd::test::paper_record(2, 4)};
  records[1].false_rate = 0.05;
  const sfd::DetectionObjective objective(model, records);
  const auto one = sfd::residual_kernel(model.Al, model.C, g);
  const auto any = sfd::output_kernel(model.Al, model.C, g);
  for (double soft : {0.0, 0.1}) {
    std::vector<sfd::RecordRates> a, b;
    CHECK(objective.evaluate(any, soft, &b) == Approx(objective.evaluate(one, soft, &a)).epsilon(1e-12));
    REQUIRE(a.size() == b.size());
    for (std::size_t i = 0; i < a.size(); ++i) CHECK(b[i].threshold == Approx(a[i].threshold).epsilon(1e-12));
  }
}

TEST_CASE("detection objective on ||r||: refusals", "[multi_output][detection]") {
  const OutputCase c = random_output_case(2, 2);
  auto rec = offset_record(c, 3, 200, false);
  rec.output_noise = {0.01};
  CHECK_THROWS_WITH(sfd::DetectionObjective(c.model, {rec}),
                    Catch::Contains("training[0].output_noise: the rates expected over output noise need one output"));
  rec.output_noise.clear();
  rec.y = rec.y.leftCols(1).eval();
  CHECK_THROWS_WITH(sfd::DetectionObjective(c.model, {rec}), Catch::Contains("training[0].y: has 1 columns for 2 outputs"));
  const auto good = offset_record(c, 3, 200, false);
  const sfd::DetectionObjective objective(c.model, {good});
  sfd::KernelGradient by_kernel;
  CHECK_THROWS_WITH(objective.evaluate(sfd::output_kernel(c.model.Al, c.model.C, c.g), 0.0, by_kernel),
                    Catch::Contains("soft"));
  CHECK_THROWS_WITH(objective.evaluate(sfd::PoleZeroFilter{}, 0.0), Catch::Contains("is for one output"));
}
