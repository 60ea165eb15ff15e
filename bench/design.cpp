// End-to-end design of the paper example, one start, each method (wall time and
// evaluations), and how often each method reaches J/J* ≤ 1.001 on 20 seeded
// random sandwich systems (docs/method.md §4.5: the gain-space search often stalls).
#include <algorithm>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "sfd/design/observer_design.hpp"
#include "sfd/paper_example.hpp"

namespace {

double worst(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); }

void BM_DesignPaper(benchmark::State& state) {
  const auto method = state.range(0) ? sfd::design::DesignMethod::GainSpace : sfd::design::DesignMethod::PoleSpace;
  state.SetLabel(sfd::design::to_string(method));
  const auto model = sfd::nominal_model(sfd::paper::plant());
  sfd::design::DesignOptions o;
  o.method = method;
  o.frequencies = {20.0, 6.0};
  o.fault_band = {0.0, 1.0};
  o.starts = 1;
  sfd::design::DesignResult r;
  for (auto _ : state) r = sfd::design::design_observer(model, 0.01, o);
  state.counters["evaluations"] = r.evaluations;
  state.counters["J_over_Jstar"] = r.ratio;
}
BENCHMARK(BM_DesignPaper)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->ComputeStatistics("max", worst);

/// Random one-output plants as in the tests: stable blocks of sizes 2–4.
sfd::NominalModel<double, sfd::DynamicDims> random_model(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0), s(-1.0, 1.0);
  auto mat = [&](Eigen::Index r, Eigen::Index c, double scale) {
    return sfd::MatrixXd(sfd::MatrixXd::NullaryExpr(r, c, [&] { return scale * s(rng); }));
  };
  auto stable = [&](Eigen::Index n) {
    sfd::MatrixXd A = mat(n, n, 1.0);
    return sfd::MatrixXd(A * ((0.5 + 0.4 * u(rng)) / sfd::spectral_radius(A)));
  };
  const Eigen::Index n1 = 2 + Eigen::Index(seed % 3), n2 = 2 + Eigen::Index((seed / 3) % 3), n = n1 + n2;
  sfd::SandwichPlant<double, sfd::DynamicDims> p;
  p.A11 = stable(n1);
  p.B11 = mat(n1, 1, 1);
  p.C1 = mat(1, n1, 1);
  p.A22 = stable(n2);
  p.B22 = mat(n2, 1, 1);
  p.C2 = mat(1, n2, 1);
  p.backlash = {0.5 + u(rng), 0.5 + u(rng), 0.1 * u(rng), 0.1 * u(rng), 0.0};
  p.mu_l = 0.5 + u(rng);
  p.dA = mat(n, n, 0.02);
  p.dB = mat(n, 1, 0.02);
  p.E = mat(n, 2, 1);
  p.Dd = mat(1, 2, 0.1);
  p.Bf = mat(n, 2, 1);
  p.Df = mat(1, 2, 1);
  return sfd::nominal_model(p);
}

void BM_DesignQuality(benchmark::State& state) {
  const auto method = state.range(0) ? sfd::design::DesignMethod::GainSpace : sfd::design::DesignMethod::PoleSpace;
  state.SetLabel(sfd::design::to_string(method));
  int reached = 0, feasible = 0;
  double worst_ratio = 0;
  for (auto _ : state) {
    reached = feasible = 0;
    worst_ratio = 0;
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      sfd::design::DesignOptions o;
      o.method = method;
      o.frequencies = {8.0 + double(seed % 5), 30.0};
      o.fault_band = {0.0, 1.0};
      o.seed = seed;
      const auto r = sfd::design::design_observer(random_model(seed), 0.01, o);
      if (r.gains.K4.size() == 0) continue;
      ++feasible;
      reached += r.ratio <= 1.001;
      worst_ratio = std::max(worst_ratio, r.ratio);
    }
  }
  state.counters["feasible_of_20"] = feasible;
  state.counters["reached_1.001_of_20"] = reached;
  state.counters["worst_J_over_Jstar"] = worst_ratio;
}
BENCHMARK(BM_DesignQuality)->Arg(0)->Arg(1)->Iterations(1)->Repetitions(1)->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
