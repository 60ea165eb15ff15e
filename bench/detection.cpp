// Cost of one detection-objective evaluation (detection_objective.hpp):
// - seeded training: the residual of a candidate observer over 12 noisy runs of
//   the paper's example (2000 samples each), fixed-size kernel (m = 4: 8 states;
//   m = 8: 12 states);
// - the same runs through the pole-zero filter (pole_zero_residual.hpp), which
//   the pole-space search scores with: the prediction error once, then the
//   cascade per candidate;
// - its value and exact gradient with the noise distribution held (what the
//   gradient search evaluates);
// - expected training: the two noise-free runs (type 1 and 2), the distribution
//   of the residual's output noise and the expected rates, by the gains' kernel
//   and by the poles' filter.
#include <array>

#include <benchmark/benchmark.h>

#include "sfd/detection_objective.hpp"
#include "sfd/noise.hpp"
#include "sfd/paper_example.hpp"
#include "sfd/plant_simulator.hpp"
#include "sfd/pole_zero_residual.hpp"
#include "sfd/zero_assignment.hpp"

namespace {

void BM_DetectionResiduals(benchmark::State& state) {
  namespace P = sfd::paper;
  const auto model = sfd::nominal_model(P::plant());
  const int runs = 12, samples = 2000;
  std::vector<sfd::MatrixXd> Bu;
  std::vector<sfd::VectorXd> y;
  for (int run = 0; run < runs; ++run) {
    sfd::PlantSimulator<double, P::Dims> sim(P::plant());
    auto out = sim.make_step();
    sfd::UniformNoise noise(std::uint64_t(run + 1));
    sfd::MatrixXd u(1, samples);
    sfd::VectorXd yr(samples);
    for (int k = 0; k < samples; ++k) {
      const Eigen::Matrix<double, 1, 1> uk{P::input(k)};
      sim.step(uk, Eigen::Vector3d{P::d1(k), P::d2(k), noise(-0.01, 0.01)},
               Eigen::Vector2d{P::fault1_actuator(k), P::fault1_sensor(k)}, out);
      u(0, k) = uk(0);
      yr(k) = out.y(0);
    }
    Bu.push_back(model.B * u);
    y.push_back(yr);
  }
  sfd::DynamicGains g = P::gains<double, sfd::Dynamic, sfd::Dynamic, sfd::Dynamic>();
  if (state.range(0) == 8) {  // two more zero pairs, as the continuation adds them
    g.K1 = sfd::zero_blocks_K1({{20, 1, false}, {6, 1, false}, {9, 0.9, false}, {43, 0.9, false}}, 0.01);
    g.K2 = sfd::MatrixXd::Constant(8, 1, 0.05);
    g.K3 = sfd::MatrixXd::Constant(4, 8, 0.05);
  }
  sfd::VectorXd mag(samples);
  for (auto _ : state) {
    const auto kernel = sfd::residual_kernel(model.Al, model.C, g);
    for (int run = 0; run < runs; ++run) sfd::residuals(kernel, Bu[std::size_t(run)], y[std::size_t(run)], mag);
    benchmark::DoNotOptimize(mag.data());
  }
  state.SetItemsProcessed(state.iterations() * runs * samples);
  state.SetLabel("m = " + std::to_string(state.range(0)) + ", 12 runs x 2000 samples");
}
BENCHMARK(BM_DetectionResiduals)->Arg(4)->Arg(8)->Unit(benchmark::kMicrosecond);

void BM_PoleZeroResiduals(benchmark::State& state) {
  namespace P = sfd::paper;
  const auto model = sfd::nominal_model(P::plant());
  const sfd::PredictionError prediction(model);
  const int runs = 12, samples = 2000;
  std::vector<sfd::VectorXd> s(runs);
  for (int run = 0; run < runs; ++run) {
    sfd::PlantSimulator<double, P::Dims> sim(P::plant());
    auto out = sim.make_step();
    sfd::UniformNoise noise(std::uint64_t(run + 1));
    sfd::MatrixXd u(samples, 1);
    sfd::VectorXd y(samples);
    for (int k = 0; k < samples; ++k) {
      const Eigen::Matrix<double, 1, 1> uk{P::input(k)};
      sim.step(uk, Eigen::Vector3d{P::d1(k), P::d2(k), noise(-0.01, 0.01)},
               Eigen::Vector2d{P::fault1_actuator(k), P::fault1_sensor(k)}, out);
      u(k, 0) = uk(0);
      y(k) = out.y(0);
    }
    prediction.apply(u, y, s[std::size_t(run)]);
  }
  const auto g = P::gains<double, sfd::Dynamic, sfd::Dynamic, sfd::Dynamic>();
  const auto filter = sfd::PoleZeroFilter::of(sfd::eigenvalues(g.K1),
                                              sfd::eigenvalues(sfd::residual_kernel(model.Al, model.C, g).Phi));
  sfd::VectorXd r(samples);
  for (auto _ : state) {
    for (int run = 0; run < runs; ++run) {
      r = s[std::size_t(run)];
      filter.apply(r);
    }
    benchmark::DoNotOptimize(r.data());
  }
  state.SetItemsProcessed(state.iterations() * runs * samples);
  state.SetLabel("m = 4, 12 runs x 2000 samples");
}
BENCHMARK(BM_PoleZeroResiduals)->Unit(benchmark::kMicrosecond);

sfd::DetectionRecord noise_free_record(int type) {
  namespace P = sfd::paper;
  const int samples = 2000;
  sfd::PlantSimulator<double, P::Dims> sim(P::plant());
  auto out = sim.make_step();
  sfd::DetectionRecord r;
  r.u.resize(samples, 1);
  r.y.resize(samples, 1);
  r.threshold = type == 1 ? P::threshold_type1 : P::threshold_type2;
  r.transient = P::transient;
  r.output_noise = {0.01};
  for (int k = 0; k < samples; ++k) {
    const Eigen::Matrix<double, 1, 1> uk{P::input(k)};
    const Eigen::Vector2d f = type == 1 ? Eigen::Vector2d{P::fault1_actuator(k), P::fault1_sensor(k)}
                                        : Eigen::Vector2d{P::fault2_actuator(k), P::fault2_sensor(k)};
    sim.step(uk, Eigen::Vector3d{P::d1(k), P::d2(k), 0.0}, f, out);
    r.u(k, 0) = uk(0);
    r.y(k) = out.y(0);
    r.faulty.push_back(f(0) != 0 || f(1) != 0);
  }
  return r;
}

void BM_DetectionExpected(benchmark::State& state) {
  namespace P = sfd::paper;
  const auto model = sfd::nominal_model(P::plant());
  const std::vector<sfd::DetectionRecord> records{noise_free_record(1), noise_free_record(2)};
  const auto g = P::gains<double, sfd::Dynamic, sfd::Dynamic, sfd::Dynamic>();
  const sfd::DetectionObjective objective(model, records);
  const auto kernel = sfd::residual_kernel(model.Al, model.C, g);
  const auto filter = sfd::PoleZeroFilter::of(sfd::eigenvalues(g.K1), sfd::eigenvalues(kernel.Phi));
  double sum = 0;
  for (auto _ : state) {
    sum += state.range(0) ? objective.evaluate(filter, 0) : objective.evaluate(sfd::residual_kernel(model.Al, model.C, g), 0);
    benchmark::DoNotOptimize(sum);
  }
  state.SetLabel(std::string(state.range(0) ? "poles' filter" : "gains' kernel") +
                 ", paper's gains, 2 noise-free runs x 2000 samples, noise distribution built once per evaluation");
}
BENCHMARK(BM_DetectionExpected)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_DetectionGradient(benchmark::State& state) {
  namespace P = sfd::paper;
  const auto model = sfd::nominal_model(P::plant());
  const std::vector<sfd::DetectionRecord> records{noise_free_record(1), noise_free_record(2)};
  const auto g = P::gains<double, sfd::Dynamic, sfd::Dynamic, sfd::Dynamic>();
  const sfd::DetectionObjective objective(model, records);
  const auto filter = sfd::PoleZeroFilter::of(sfd::eigenvalues(g.K1),
                                              sfd::eigenvalues(sfd::residual_kernel(model.Al, model.C, g).Phi));
  const auto noise = objective.noise_at(filter);
  std::vector<std::array<double, 2>> gz, gp;
  double sum = 0;
  for (auto _ : state) {
    sum += objective.evaluate(filter, 0, noise, gz, gp);
    benchmark::DoNotOptimize(sum);
  }
  state.SetLabel("value and gradient by all 12 coefficients, paper's gains, 2 noise-free runs x 2000 samples, noise held");
}
BENCHMARK(BM_DetectionGradient)->Unit(benchmark::kMicrosecond);

void BM_ResidualNoiseDistribution(benchmark::State& state) {
  namespace P = sfd::paper;
  const auto model = sfd::nominal_model(P::plant());
  const auto kernel = sfd::residual_kernel(model.Al, model.C,
                                                           P::gains<double, sfd::Dynamic, sfd::Dynamic, sfd::Dynamic>());
  sfd::detail::NoiseScratch scratch;
  for (auto _ : state) {
    sfd::detail::residual_noise(kernel, {0.01}, 2000, scratch);
    benchmark::DoNotOptimize(scratch.noise.variance());
  }
  state.SetLabel("impulse response and CDF grid, paper's gains");
}
BENCHMARK(BM_ResidualNoiseDistribution)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
