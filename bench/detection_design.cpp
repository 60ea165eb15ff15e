// The detection design against the J design as sfd-design --objective detection
// runs them, with its defaults: the J design, then the detection design with it as
// one of the starts, trained on each scenario at its own and at drawn fault onsets;
// both evaluated on seeds 1–20, on the shifted scenarios and at 20 random onset sets
// (docs/method.md §6.2). On the paper's example and on the two-encoder drive
// (examples/two_encoder_drive.json: two outputs, a 2 % target false rate).
#include <filesystem>
#include <string>

#include <benchmark/benchmark.h>

#include "sfd/design/detection_design.hpp"
#include "sfd/design/observer_design.hpp"
#include "sfd_app/design_report.hpp"
#include "sfd_app/design_setup.hpp"

namespace {

void detection_design(benchmark::State& state, const std::string& example, bool expected) {
  const auto c = sfd::app::load_config(std::filesystem::path(SFD_SOURCE_DIR) / "examples" / example);
  const sfd::app::DesignArguments a;  // sfd-design's defaults
  const auto model = sfd::nominal_model(c.plant);
  auto jo = sfd::app::design_options(c, a);
  if (jo.frequencies.empty())  // as sfd-design: identified from the fault-free residual, not timed
    jo.frequencies = sfd::app::identify(c, c.design.identify_with, c.design.peaks, jo.fault_band).frequencies;
  for (auto _ : state) {
    const auto j = sfd::design::design_observer(model, c.sample_time, jo);
    const auto training = sfd::app::training_set(c, expected, a.train_seeds, a.train_phases, a.train_onsets);
    auto o = sfd::app::detection_options(jo, j.frequencies, a);
    o.start_gains = {j.gains};
    const auto det = sfd::design::design_for_detection(model, c.sample_time, training.records, o);
    state.PauseTiming();  // the design is timed, not the evaluation
    auto eval = c;
    eval.observers = {{"J", j.gains}, {"detection", det.gains}};
    std::vector<std::uint64_t> seeds;
    for (std::uint64_t s = 1; s <= 20; ++s) seeds.push_back(s);
    const auto ev = sfd::app::evaluate_observers(eval, seeds, a.shift, a.onset_sets);
    state.counters["detection_training_points"] = det.objective;
    for (std::size_t i : {0, 1}) {
      const std::string who = i == 0 ? "J_design_" : "detection_";
      state.counters[who + "seen_sum"] = sfd::app::rate_sum(ev.seen, i);
      state.counters[who + "unseen_sum"] = sfd::app::rate_sum(ev.unseen, i);
      const auto random = sfd::app::stats(sfd::app::random_onset_sums(ev.random, i));
      state.counters[who + "random_onsets_sum"] = random.mean;
      state.counters[who + "random_onsets_max"] = random.max;
    }
    state.counters["evaluations"] = det.evaluations;
    state.counters["detection_seconds"] = det.seconds;
    state.ResumeTiming();
  }
}

void BM_PaperDetection(benchmark::State& state) { detection_design(state, "paper.json", true); }
void BM_TwoEncoderDetection(benchmark::State& state) { detection_design(state, "two_encoder_drive.json", false); }
BENCHMARK(BM_PaperDetection)->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK(BM_TwoEncoderDetection)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
