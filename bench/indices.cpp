// Cost of the frequency-domain indices (docs/method.md §4.1): one certified J for the
// paper's design and the sweep alone that the design searches use, one level
// set, a 1000-point sweep by the Hessenberg and the dense path, and how
// certified H∞,F grows with the state dimension.
#include <algorithm>

#include <benchmark/benchmark.h>

#include "sfd/indices.hpp"
#include "sfd/noise.hpp"
#include "sfd/paper_example.hpp"

namespace {

double worst(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); }

const sfd::ErrorDynamics<double>& paper_system() {
  static const auto e = sfd::error_dynamics(sfd::nominal_model(sfd::paper::plant()), sfd::paper::gains());
  return e;
}

void BM_J_Paper(benchmark::State& state) {
  const double T = sfd::paper::sample_time;
  const auto& e = paper_system();
  for (auto _ : state) {
    const auto p = sfd::performance_index(e, sfd::FrequencyBand::full(T), sfd::FrequencyBand{0.0, 1.0}, T);
    benchmark::DoNotOptimize(p.J);
  }
}
BENCHMARK(BM_J_Paper)->Unit(benchmark::kMicrosecond)->ComputeStatistics("max", worst);

void BM_J_Paper_SweepOnly(benchmark::State& state) {
  const double T = sfd::paper::sample_time;
  const auto& e = paper_system();
  const sfd::Poles poles(e.A);
  for (auto _ : state) {
    const auto p = sfd::performance_index(e, sfd::FrequencyBand::full(T), sfd::FrequencyBand{0.0, 1.0}, T, poles,
                                          /*certify=*/false);
    benchmark::DoNotOptimize(p.J);
  }
}
BENCHMARK(BM_J_Paper_SweepOnly)->Unit(benchmark::kMicrosecond)->ComputeStatistics("max", worst);

void BM_LevelSet_Paper(benchmark::State& state) {
  const double T = sfd::paper::sample_time;
  const auto sets = sfd::LevelSets::frobenius(sfd::disturbance_channel(paper_system(), T));
  bool ok = false;
  for (auto _ : state) benchmark::DoNotOptimize(sets.crossings(5.0, T, ok).size());
}
BENCHMARK(BM_LevelSet_Paper)->Unit(benchmark::kMicrosecond)->ComputeStatistics("max", worst);

void BM_Sweep1000_Hessenberg(benchmark::State& state) {
  const double T = sfd::paper::sample_time;
  const auto sys = sfd::disturbance_channel(paper_system(), T);
  for (auto _ : state) {
    sfd::FrequencyResponse fr(sys);
    double m = 0;
    for (int i = 0; i < 1000; ++i) m = std::max(m, fr.frobenius_norm(sfd::pi / T * i / 999.0));
    benchmark::DoNotOptimize(m);
  }
}
BENCHMARK(BM_Sweep1000_Hessenberg)->Unit(benchmark::kMicrosecond)->ComputeStatistics("max", worst);

void BM_Sweep1000_Dense(benchmark::State& state) {
  const double T = sfd::paper::sample_time;
  const auto sys = sfd::disturbance_channel(paper_system(), T);
  for (auto _ : state) {
    double m = 0;
    for (int i = 0; i < 1000; ++i) m = std::max(m, sfd::frequency_response_dense(sys, sfd::pi / T * i / 999.0).norm());
    benchmark::DoNotOptimize(m);
  }
}
BENCHMARK(BM_Sweep1000_Dense)->Unit(benchmark::kMicrosecond)->ComputeStatistics("max", worst);

/// H∞,F of a random stable system with n states, 10 inputs, 1 output.
void BM_HinfF_States(benchmark::State& state) {
  const Eigen::Index n = state.range(0);
  const double T = 0.01;
  sfd::UniformNoise noise(1);  // a portable mapping of the engine's bits
  auto u = [&] { return noise(-1.0, 1.0); };
  sfd::MatrixXd A = sfd::MatrixXd::NullaryExpr(n, n, [&] { return u(); });
  A *= 0.98 / sfd::spectral_radius(A);
  const sfd::StateSpace<double> sys{A, sfd::MatrixXd::NullaryExpr(n, 10, [&] { return u(); }),
                                    sfd::MatrixXd::NullaryExpr(1, n, [&] { return u(); }), sfd::MatrixXd::Zero(1, 10), T};
  for (auto _ : state) benchmark::DoNotOptimize(sfd::hinf_f(sys, sfd::FrequencyBand::full(T)).value);
}
BENCHMARK(BM_HinfF_States)->Arg(8)->Arg(16)->Arg(32)->Arg(64)->Unit(benchmark::kMicrosecond)->ComputeStatistics("max", worst);

}  // namespace

BENCHMARK_MAIN();
