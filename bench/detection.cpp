// Cost of one detection-objective evaluation (design/detection_design.hpp): the
// residual of a candidate observer over the training runs, here 12 runs of the
// paper's example (2000 samples each), with the fixed-size kernel (m = 4: 8
// states; m = 8: 12 states) and the paper's gains; per sample in the label.
#include <benchmark/benchmark.h>

#include "sfd/design/detection_design.hpp"
#include "sfd/paper_example.hpp"
#include "sfd/plant_simulator.hpp"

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
    g.K1 = sfd::design::detail::notch_K1({{1, 20}, {1, 6}, {0.9, 9}, {0.9, 43}}, 0.01);
    g.K2 = sfd::MatrixXd::Constant(8, 1, 0.05);
    g.K3 = sfd::MatrixXd::Constant(4, 8, 0.05);
  }
  sfd::VectorXd mag(samples);
  for (auto _ : state) {
    const auto kernel = sfd::design::detail::residual_kernel(model.Al, model.C, g);
    for (int run = 0; run < runs; ++run) sfd::design::detail::residual_magnitudes(kernel, Bu[std::size_t(run)], y[std::size_t(run)], mag);
    benchmark::DoNotOptimize(mag.data());
  }
  state.SetItemsProcessed(state.iterations() * runs * samples);
  state.SetLabel("m = " + std::to_string(state.range(0)) + ", 12 runs x 2000 samples");
}
BENCHMARK(BM_DetectionResiduals)->Arg(4)->Arg(8)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
