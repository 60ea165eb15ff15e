// Cost of one observer step (the hot path users link into control code) and of
// one plant step, for the paper example, fixed and dynamic sizes.
#include <algorithm>
#include <vector>

#include <benchmark/benchmark.h>

#include "sfd/observer.hpp"
#include "sfd/paper_example.hpp"
#include "sfd/plant_simulator.hpp"

namespace {

double worst(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); }

template <typename Obs, typename In, typename Out>
void run_observer(benchmark::State& state, Obs& obs, In& u, Out& y) {
  int k = 0;
  for (auto _ : state) {
    u(0) = sfd::paper::input(k & 1023);
    y(0) = 0.01 * (k & 255);
    benchmark::DoNotOptimize(obs.step(u, y)(0));
    ++k;
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_ObserverStep_Fixed(benchmark::State& state) {
  using Dims = sfd::paper::Dims;
  sfd::ObserverFor<double, Dims, 4> obs(sfd::nominal_model(sfd::paper::plant<double, Dims>()), sfd::paper::gains());
  sfd::Vector<double, 1> u, y;
  run_observer(state, obs, u, y);
}
BENCHMARK(BM_ObserverStep_Fixed)->ComputeStatistics("max", worst);

void BM_ObserverStep_FixedFloat(benchmark::State& state) {
  using Dims = sfd::paper::Dims;
  sfd::ObserverFor<float, Dims, 4> obs(sfd::nominal_model(sfd::paper::plant<float, Dims>()), sfd::paper::gains<float>());
  sfd::Vector<float, 1> u, y;
  run_observer(state, obs, u, y);
}
BENCHMARK(BM_ObserverStep_FixedFloat)->ComputeStatistics("max", worst);

void BM_ObserverStep_Dynamic(benchmark::State& state) {
  sfd::DynamicObserver<> obs(
      sfd::nominal_model(sfd::paper::plant<double, sfd::DynamicDims>()),
      sfd::paper::gains<double, sfd::Dynamic, sfd::Dynamic, sfd::Dynamic>());
  sfd::VectorXd u(1), y(1);
  run_observer(state, obs, u, y);
}
BENCHMARK(BM_ObserverStep_Dynamic)->ComputeStatistics("max", worst);

void BM_PlantStep_Fixed(benchmark::State& state) {
  using Dims = sfd::paper::Dims;
  sfd::PlantSimulator<double, Dims> sim(sfd::paper::plant<double, Dims>());
  auto s = sim.make_step();
  sfd::Vector<double, 1> u;
  const sfd::Vector<double, 3> d(0.1, 0.05, 0.0);
  const sfd::Vector<double, 2> f(0.0, 0.0);
  int k = 0;
  for (auto _ : state) {
    u(0) = sfd::paper::input(k++ % 2000);
    sim.step(u, d, f, s);
    benchmark::DoNotOptimize(s.y(0));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PlantStep_Fixed)->ComputeStatistics("max", worst);

}  // namespace

BENCHMARK_MAIN();
