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

const sfd::design::DesignMethod methods[] = {sfd::design::DesignMethod::PoleSpace,
                                              sfd::design::DesignMethod::GainSpace,
                                              sfd::design::DesignMethod::GainGradient};

void BM_DesignQuality(benchmark::State& state) {
  const auto method = methods[state.range(0)];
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
BENCHMARK(BM_DesignQuality)->Arg(0)->Arg(1)->Arg(2)->Iterations(1)->Repetitions(1)->Unit(benchmark::kSecond);

/// A gearbox output encoder and a load encoder on a compliant coupling after the gear's
/// play (T = 5 ms; L1 a speed-controlled motor, L2 the shaft and load): two outputs.
sfd::DynamicModel two_encoder_drive() {
  sfd::SandwichPlant<double, sfd::DynamicDims> p;
  p.A11.resize(2, 2);
  p.A11 << 0.9895, 0.0045, -4.04, 0.8008;
  p.B11.resize(2, 1);
  p.B11 << 0.0105, 4.04;
  p.C1.resize(1, 2);
  p.C1 << 1, 0;
  p.nonlinearity = {1.0, 1.0, 0.01, 0.01, 0.0};
  p.A22.resize(3, 3);
  p.A22 << 0.90, 0.0, 0.0,  //
      0.05, 0.956, 0.0048,  //
      0.0, -17.2, 0.899;
  p.B22.resize(3);
  p.B22 << 0.10, 0.0, 0.0;
  p.C2.resize(2, 3);
  p.C2 << 1, 0, 0,  // the gearbox output angle
      0, 1, 0;      // the load angle
  const Eigen::Index n = 5;
  p.dA = sfd::MatrixXd::Zero(n, n);
  p.dB = sfd::MatrixXd::Zero(n, 1);
  p.E = sfd::MatrixXd::Zero(n, 3);
  p.E(1, 0) = 0.0045;  // torque ripple on the motor
  p.E(4, 1) = 0.0048;  // load torque
  p.Dd = sfd::MatrixXd::Zero(2, 3);
  p.Dd(0, 2) = p.Dd(1, 2) = 1;  // encoder noise
  p.Bf = sfd::MatrixXd::Zero(n, 2);
  p.Bf(0, 0) = 0.0105, p.Bf(1, 0) = 4.04;  // a command offset
  p.Df = sfd::MatrixXd::Zero(2, 2);
  p.Df(1, 1) = 1;  // a load encoder offset
  return sfd::nominal_model(p);
}

/// Two outputs, the gain-space searches on the same starts: 20 seeded random plants and
/// the two-encoder drive. Counts the plants where the gradient search's certified J is
/// lower than COBYLA's, and each search's total time.
void BM_TwoOutputDesign(benchmark::State& state) {
  int lower = 0, plants = 0;
  double t_cobyla = 0, t_gradient = 0, worst_gain = 0, best_gain = 1e300;
  for (auto _ : state) {
    lower = plants = 0;
    t_cobyla = t_gradient = 0;
    for (std::uint64_t seed = 1; seed <= 21; ++seed) {
      std::mt19937_64 rng(seed);
      const auto model = seed <= 20 ? sfd::nominal_model(sfd::test::random_plant(rng, 2 + seed % 3, 2 + (seed / 3) % 3, 1, 2, 2, 2))
                                    : two_encoder_drive();
      const double T = seed <= 20 ? 0.01 : 0.005;
      sfd::design::DesignOptions o;
      o.frequencies = seed <= 20 ? std::vector<double>{8.0 + double(seed % 5), 30.0} : std::vector<double>{35.0, 9.0};
      o.fault_band = {0.0, seed <= 20 ? 1.0 : 0.5};
      o.seed = seed;
      o.method = sfd::design::DesignMethod::GainSpace;
      const auto cobyla = sfd::design::design_observer(model, T, o);
      o.method = sfd::design::DesignMethod::GainGradient;
      const auto gradient = sfd::design::design_observer(model, T, o);
      if (cobyla.gains.K4.size() == 0 || gradient.gains.K4.size() == 0) continue;
      ++plants;
      lower += gradient.index.J < cobyla.index.J;
      worst_gain = std::max(worst_gain, gradient.index.J / cobyla.index.J);
      best_gain = std::min(best_gain, gradient.index.J / cobyla.index.J);
      t_cobyla += cobyla.seconds;
      t_gradient += gradient.seconds;
    }
  }
  state.counters["plants"] = plants;
  state.counters["gradient_lower_J"] = lower;
  state.counters["worst_J_gradient_over_cobyla"] = worst_gain;
  state.counters["best_J_gradient_over_cobyla"] = best_gain;
  state.counters["seconds_cobyla"] = t_cobyla;
  state.counters["seconds_gradient"] = t_gradient;
}
BENCHMARK(BM_TwoOutputDesign)->Iterations(1)->Repetitions(1)->Unit(benchmark::kSecond);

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
