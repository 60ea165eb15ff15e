// End-to-end design of the paper example, one start, each method (wall time and
// evaluations), and how often each method reaches J/J* ≤ 1.001 on 20 seeded
// random sandwich systems (docs/method.md §4.5: the gain-space search often stalls);
// the detection design of the paper example on its expected-rate training runs,
// by gradient and by COBYLA (wall time, evaluations, training objective).
#include <algorithm>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "sfd/design/detection_design.hpp"
#include "sfd/design/observer_design.hpp"
#include "sfd/paper_example.hpp"
#include "test_support.hpp"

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

/// The random one-output plants of the design tests (tests/test_support.hpp).
sfd::DynamicModel random_model(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  return sfd::nominal_model(sfd::test::random_plant(rng, 2 + seed % 3, 2 + (seed / 3) % 3, 1, 1, 2, 2));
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

void BM_DetectionDesignPaper(benchmark::State& state) {
  const auto model = sfd::nominal_model(sfd::paper::plant());
  std::vector<sfd::DetectionRecord> training{sfd::test::paper_record(1, 1, 2000, 0.0),
                                             sfd::test::paper_record(2, 1, 2000, 0.0)};
  for (auto& r : training) r.output_noise = {0.01};
  sfd::design::DetectionOptions o;
  o.frequencies = {6.0, 20.0};
  o.search = state.range(0) ? sfd::design::DetectionSearchMethod::Cobyla : sfd::design::DetectionSearchMethod::Gradient;
  sfd::design::DetectionResult r;
  for (auto _ : state) r = sfd::design::design_for_detection(model, 0.01, training, o);
  state.counters["evaluations"] = r.evaluations;
  state.counters["training_points"] = r.objective;
  state.SetLabel(std::string(state.range(0) ? "cobyla" : "gradient") + ", 8 starts, 2 free pairs, all cores");
}
BENCHMARK(BM_DetectionDesignPaper)->Arg(0)->Arg(1)->Iterations(1)->Repetitions(1)->Unit(benchmark::kSecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
