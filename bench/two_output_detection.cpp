// The detection design for two outputs against the J design on the two-encoder drive
// (examples/two_encoder_drive.json), as sfd-design --objective detection runs them:
// the J design by the gain-space gradient search, then the detection design with it as
// one of the starts; both evaluated on seeds 1–20 and on the shifted scenarios.
#include <filesystem>

#include <benchmark/benchmark.h>

#include "sfd/design/detection_design.hpp"
#include "sfd/design/observer_design.hpp"
#include "sfd_app/design_report.hpp"
#include "sfd_app/design_setup.hpp"

namespace {

void BM_TwoOutputDetection(benchmark::State& state) {
  const auto c = sfd::app::load_config(std::filesystem::path(SFD_SOURCE_DIR) / "examples" / "two_encoder_drive.json");
  const sfd::app::DesignArguments a;  // sfd-design's defaults
  const auto model = sfd::nominal_model(c.plant);
  for (auto _ : state) {
    const auto jo = sfd::app::design_options(c, a);
    const auto j = sfd::design::design_observer(model, c.sample_time, jo);
    const auto training = sfd::app::training_set(c, false, a.train_seeds, a.train_phases, a.train_onsets);
    auto o = sfd::app::detection_options(jo, j.frequencies, a);
    o.start_gains = {j.gains};
    const auto det = sfd::design::design_for_detection(model, c.sample_time, training.records, o);
    state.PauseTiming();  // the design is timed, not the evaluation
    auto eval = c;
    eval.observers = {{"J", j.gains}, {"detection", det.gains}};
    std::vector<std::uint64_t> seeds;
    for (std::uint64_t s = 1; s <= 20; ++s) seeds.push_back(s);
    const auto ev = sfd::app::evaluate_observers(eval, seeds, a.shift);
    const sfd::DetectionObjective objective(model, training.records);
    state.counters["J_design_training_points"] = objective(j.gains, 0);
    state.counters["detection_training_points"] = det.objective;
    state.counters["J_design_seen_sum"] = sfd::app::rate_sum(ev.seen, 0);
    state.counters["detection_seen_sum"] = sfd::app::rate_sum(ev.seen, 1);
    state.counters["J_design_unseen_sum"] = sfd::app::rate_sum(ev.unseen, 0);
    state.counters["detection_unseen_sum"] = sfd::app::rate_sum(ev.unseen, 1);
    state.counters["evaluations"] = det.evaluations;
    state.counters["detection_seconds"] = det.seconds;
    state.ResumeTiming();
  }
}
BENCHMARK(BM_TwoOutputDetection)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
