// sfd-design: design the gains of a robust fault-detection observer for a
// sandwich system with backlash (docs/method.md §4): identify the dominant disturbance
// frequencies, assign them as zeros, optimise the rest, write the gains.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <exception>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "sfd/design/detection_design.hpp"
#include "sfd/design/observer_design.hpp"
#include "sfd/error.hpp"
#include "sfd/error_dynamics.hpp"
#include "sfd_app/arguments.hpp"
#include "sfd_app/config.hpp"
#include "sfd_app/design_report.hpp"
#include "sfd_app/design_setup.hpp"
#include "sfd_app/embedded_header.hpp"
#include "sfd_app/exit_code.hpp"
#include "sfd_app/onsets.hpp"
#include "sfd_app/output_file.hpp"
#include "sfd_app/plots.hpp"
#include "sfd_app/progress.hpp"
#include "sfd_app/records.hpp"
#include "sfd_app/simulation.hpp"
#include "sfd_app/summary.hpp"

using sfd::app::ExitCode;
using sfd::app::status;
using sfd::app::signal_status;
using sfd::app::first_phase_seed;

namespace {

std::atomic<bool> interrupted{false};
// SIGINT or SIGTERM asks the design to stop and keep its best so far (each
// time: one Ctrl-C may arrive twice, from a terminal and from a wrapper such as
// timeout(1) signalling its process group).
std::atomic<int> stopped_by{0};
std::atomic<bool> out_of_time{false};  // --max-time passed
bool on_interrupt(int sig) {
  stopped_by = sig;
  interrupted = true;
  return true;
}

/// Raises `interrupted` once --max-time has passed, unless the command ends first:
/// the searches then stop as on SIGINT and keep their best.
class Deadline {
 public:
  explicit Deadline(std::optional<double> seconds) {
    if (!seconds) return;
    watcher_ = std::thread([this, s = *seconds] {
      std::unique_lock<std::mutex> lock(mutex_);
      if (!ended_cv_.wait_for(lock, std::chrono::duration<double>(s), [this] { return ended_; })) {
        out_of_time = true;
        interrupted = true;
      }
    });
  }
  ~Deadline() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ended_ = true;
    }
    ended_cv_.notify_all();
    if (watcher_.joinable()) watcher_.join();
  }
  Deadline(const Deadline&) = delete;
  Deadline& operator=(const Deadline&) = delete;

 private:
  std::mutex mutex_;
  std::condition_variable ended_cv_;
  bool ended_ = false;
  std::thread watcher_;
};

/// The exit status and the word for a design that stopped early: a signal's
/// (130, 143) before the time budget's (5).
int stopped_status() {
  if (stopped_by || !out_of_time) return signal_status(stopped_by ? stopped_by.load() : SIGINT);
  return status(ExitCode::OutOfTime);
}
const char* stopped_word() { return !stopped_by && out_of_time ? "stopped at --max-time" : "interrupted"; }

/// The frequencies to assign: the command line's or the file's, else those
/// identified from a fault-free residual (kept for the spectrum plot).
std::optional<sfd::app::Identification> choose_frequencies(const sfd::app::Config& c, const sfd::app::DesignArguments& a,
                                                           sfd::design::DesignOptions& o, std::string& source) {
  source = "given";
  if (!o.frequencies.empty()) return std::nullopt;
  auto seen = sfd::app::identify(c, c.design.identify_with, a.peaks.value_or(c.design.peaks), o.fault_band, &interrupted);
  o.frequencies = seen.frequencies;
  source = "identified from the fault-free residual of '" + seen.observer + "'";
  if (seen.last < c.samples)  // a long run: the first identification_window samples after the transient
    source += " over samples " + std::to_string(seen.first) + "-" + std::to_string(seen.last - 1);
  return seen;
}

void show_j_progress(sfd::app::Progress& progress, const sfd::design::DesignProgress& p) {
  char line[160];
  std::snprintf(line, sizeof line, "J design: start %d/%d, %d evaluations, best J/J* %.6f", p.start, p.starts,
                p.evaluations, p.best_ratio);
  progress.update(line, double(p.start - 1) / p.starts);
}

void show_detection_progress(sfd::app::Progress& progress, const sfd::design::DetectionProgress& p, int pairs) {
  char line[200];
  if (p.phase == 0)
    std::snprintf(line, sizeof line, "detection design, phase 1 of %d (the %d starts): %d done, %d evaluations, best %.3f",
                  1 + pairs, p.starts, p.starts_done, p.evaluations, p.best);
  else
    std::snprintf(line, sizeof line, "detection design, phase %d of %d (free zero pair %d): %d/%d tries done, "
                  "%d evaluations, best %.3f", 1 + p.phase, 1 + pairs, p.phase, p.starts_done, p.starts, p.evaluations, p.best);
  const double within = p.starts > 0 ? double(p.starts_done) / p.starts : 0;
  progress.update(line, (p.phase + within) / (1 + pairs));
}

/// Why --eval-seeds may not be used: one of them also draws training phases
/// (the unseen table draws its phases from the evaluation seeds). `onsets`: per scenario.
void check_phase_seeds(const sfd::app::DesignArguments& a, std::size_t scenarios, int onsets) {
  auto refuse = [&](std::uint64_t first, std::uint64_t count, const char* option) {
    for (auto s : a.eval_seeds)
      if (s >= first && s < first + count)
        throw sfd::Error("--eval-seeds", "seed " + std::to_string(s) + " also draws training phases (" + option +
                                             " uses seeds " + std::to_string(first) + " to " +
                                             std::to_string(first + count - 1) + ")");
  };
  refuse(first_phase_seed, std::uint64_t(a.train_phases - 1), "--train-phases");
  refuse(sfd::app::first_onset_seed, std::uint64_t(onsets) * scenarios, "--train-onsets");
}

/// Residual CSVs and plots of every scenario at one seed, beside the gains file.
void write_residual_plots(const sfd::app::Config& c, const std::string& stem, std::uint64_t seed,
                          sfd::app::OutputSet& outputs, nlohmann::json& summary) {
  std::vector<std::string> written;
  for (const auto& sc : c.scenarios) {
    const std::string base = stem + "." + sc.name;
    const auto run = sfd::app::simulate_to_file(c, sc, seed, 5, outputs.add(base + ".csv"), false);
    outputs.write(base + ".svg", sfd::app::render_svg(run.plot));
    written.push_back(base + ".svg");
  }
  summary["outputs"]["residual_plots"] = written;
  summary["outputs"]["residual_seed"] = seed;
}

/// Where the plots go: beside the gains file, named after it without ".json".
std::string plot_stem(std::string output) {
  if (output.size() > 5 && output.compare(output.size() - 5, 5, ".json") == 0) output.resize(output.size() - 5);
  return output;
}

/// "residuals (seed …): a.svg, b.svg (and .csv)" for the plots written.
void print_residual_plots(const nlohmann::json& outputs) {
  if (!outputs.contains("residual_plots")) return;
  std::printf("residuals (seed %llu):", outputs["residual_seed"].get<unsigned long long>());
  const auto& plots = outputs["residual_plots"];
  for (std::size_t i = 0; i < plots.size(); ++i) std::printf("%s %s", i ? "," : "", plots[i].get<std::string>().c_str());
  std::printf(" (and .csv)\n");
}

/// The detection design from the J design `j`, its evaluation against the
/// configuration's observers and the J design, and its residual plots. Returns
/// what the gains file then holds, and in `record` its "detection" record; an
/// interrupted design leaves `shown` the J design.
bool detection_stage(const sfd::app::Config& config, const sfd::app::DesignArguments& a,
                     const sfd::design::DesignResult& j, const sfd::design::DesignOptions& o,
                     sfd::design::DesignReport& shown, nlohmann::json& record, nlohmann::json& summary,
                     sfd::app::OutputSet& outputs, const std::string& stem) {
  const auto training = sfd::app::training_set(config, a.train_noise == "expected", a.train_seeds, a.train_phases,
                                               a.train_onsets);
  check_phase_seeds(a, config.scenarios.size(), training.onsets);  // the onsets training resolved to
  if (!training.expectation_refused.empty()) {
    std::printf("note: %s, so training uses noise seeds %s instead of the expectation over output noise\n",
                training.expectation_refused.c_str(), sfd::app::seed_ranges(a.train_seeds).c_str());
    sfd::app::check_disjoint_seeds(a.train_seeds, a.eval_seeds);
  }
  auto dopt = sfd::app::detection_options(o, j.frequencies, a);
  if (j.gains.K4.size() > 0) dopt.start_gains = {j.gains};  // the J design is one of the starts
  sfd::app::Progress progress("sfd-design", a.quiet);
  dopt.progress = [&](const sfd::design::DetectionProgress& p) { show_detection_progress(progress, p, dopt.free_zero_pairs); };
  const auto det = sfd::design::design_for_detection(sfd::nominal_model(config.plant), config.sample_time,
                                                     training.records, dopt);
  progress.finish();
  sfd::app::print_detection_search(det, training, dopt);
  if (det.gains.K4.size() == 0 && det.status == sfd::design::DesignStatus::ForcedStop) {
    std::printf("note: %s before a detection start finished; writing the J design\n", stopped_word());
    shown.status = det.status;
    return true;
  }
  if (det.gains.K4.size() == 0) {
    std::fprintf(stderr, "sfd-design: error: no detection design (%s)\n", det.message.c_str());
    summary["error"] = "no detection design (" + det.message + ")";
    return false;
  }
  sfd::app::print_detection_figures(det, training);
  sfd::app::Config eval = config;
  eval.observers.push_back({"J-optimal", j.gains});
  eval.observers.push_back({"detection", det.gains});
  const auto ev = sfd::app::evaluate_observers(eval, a.eval_seeds, a.shift, a.onset_sets);
  sfd::app::print_evaluation(ev, training.expected_over ? "no seed" : sfd::app::seed_ranges(training.seeds));
  write_residual_plots(eval, stem, a.eval_seeds.front(), outputs, summary);
  shown = det;
  summary["detection_design"] = sfd::app::detection_summary(det, training);
  summary["evaluation"] = sfd::app::evaluation_summary(ev);
  record = sfd::app::detection_gains_record(det, training, config.recovery, a.eval_seeds);
  return true;
}

/// The gains file, the embedded header and the frequency-response and spectrum plots.
void write_design(const sfd::app::Config& config, const sfd::app::DesignArguments& a, const sfd::design::DesignResult& j,
                  const sfd::design::DesignOptions& o, const sfd::design::DesignReport& shown,
                  const nlohmann::json& detection, const std::optional<sfd::app::Identification>& seen,
                  const std::string& stem, sfd::app::OutputSet& outputs, nlohmann::json& summary) {
  const double T = config.sample_time;
  const std::string method = detection.is_null() ? sfd::design::to_string(j.method) : "detection";
  nlohmann::json file = sfd::app::gains_record(shown.gains, config);
  file["assigned_frequencies"] = j.frequencies;
  if (!detection.is_null()) file["detection"] = detection;
  file["design"] = sfd::app::design_record(shown, method, o, T);
  outputs.write(a.output, file.dump(2) + "\n");
  std::printf("gains: %s\n", a.output.c_str());
  summary["design"] = file["design"];
  summary["outputs"]["gains"] = a.output;
  if (!a.header.empty()) {
    sfd::app::EmbeddedHeaderOptions h;
    h.output_scales = config.output_scales;
    h.origin = "Designed by sfd-design from " + a.config + " (" +
               (detection.is_null() ? method + "-space" : std::string("detection objective")) +
               (shown.no_bound.empty() ? ", J/J* = " + std::to_string(shown.ratio) : std::string(", no bound J*")) + ").";
    const auto header = sfd::app::embedded_observer_header(config.plant, T, shown.gains, h);
    if (!header.note.empty()) std::fprintf(stderr, "note: %s\n", header.note.c_str());
    outputs.write(a.header, header.text);
    std::printf("header: %s%s\n", a.header.c_str(),
                header.free_directions ? (" (re-centred along " + std::to_string(header.free_directions) +
                                          " free direction(s))").c_str() : "");
    summary["outputs"]["header"] = a.header;
  }
  const sfd::app::FrequencyPlotStyle style{a.frequency_axis == "log", a.magnitude == "db"};
  const auto e = sfd::error_dynamics(sfd::nominal_model(config.plant), shown.gains);
  const sfd::app::DesignFigures figures{shown.index.hinf, shown.index.hminus, shown.index.J, shown.limit.value,
                                        shown.ratio, shown.spectral_radius, shown.no_bound.empty()};
  outputs.write(stem + ".response.svg",
                sfd::app::render_svg(sfd::app::response_figure(sfd::disturbance_channel(e, T), sfd::fault_channel(e, T),
                                                               o.fault_band, figures, style)));
  std::printf("plots: %s.response.svg", stem.c_str());
  summary["outputs"]["plots"].push_back(stem + ".response.svg");
  if (seen) {
    outputs.write(stem + ".spectrum.svg", sfd::app::render_svg(sfd::app::spectrum_figure(
                                              seen->observer, seen->spectrum, seen->peaks, o.fault_band, style)));
    std::printf(", %s.spectrum.svg", stem.c_str());
    summary["outputs"]["plots"].push_back(stem + ".spectrum.svg");
  }
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  sfd::app::DesignArguments a;
  const auto parsed = sfd::app::parse_design_arguments(argc, argv, a);
  if (!parsed.run()) {
    std::fputs(parsed.message.c_str(), parsed.exit_code == 0 ? stdout : stderr);
    return parsed.exit_code;
  }
  sfd::app::install_cleanup_handlers(on_interrupt);
  const Deadline deadline(a.max_time);

  std::optional<sfd::app::Progress> progress;  // ended before anything else goes to stderr
  nlohmann::json summary = sfd::app::summary_head("sfd-design");  // what --summary-json writes
  auto fail = [&](const std::string& error) {
    summary["error"] = error;
    if (!a.summary_json.empty()) sfd::app::write_output(a.summary_json, summary.dump(2) + "\n");
    return status(ExitCode::NoDesign);
  };
  try {
    if (a.summary_json == "-" || a.output == "-") sfd::app::keep_stdout_for_data();
    const auto config = sfd::app::load_config(a.config);
    {  // Outputs that collide with each other or with a file read, refused before any design runs.
      const std::string stem = plot_stem(a.output);
      std::vector<std::filesystem::path> written{a.output, stem + ".response.svg", stem + ".spectrum.svg"};
      if (a.objective == "detection")
        for (const auto& sc : config.scenarios)
          for (const char* ext : {".csv", ".svg"}) written.push_back(stem + "." + sc.name + ext);
      for (const auto& extra : {a.header, a.summary_json})
        if (!extra.empty()) written.push_back(extra);
      sfd::app::check_distinct_outputs(written);
      for (const auto& out : written)
        for (const auto& in : config.files_read()) sfd::app::check_not_input(out, in, "the output");
    }
    if (a.objective == "detection") sfd::app::check_shift(config, a.shift, "--shift");  // before any design runs
    if (const auto note = sfd::app::mu_l_note(config); !note.empty()) std::fprintf(stderr, "sfd-design: %s\n", note.c_str());
    summary["config"] = a.config;
    auto o = sfd::app::design_options(config, a);
    std::string source;
    const auto seen = choose_frequencies(config, a, o, source);
    o.stop = &interrupted;
    progress.emplace("sfd-design", a.quiet);
    o.progress = [&](const sfd::design::DesignProgress& p) { show_j_progress(*progress, p); };
    const auto r = sfd::design::design_observer(sfd::nominal_model(config.plant), config.sample_time, o);
    progress.reset();
    sfd::app::print_j_search(r, o, source);
    summary["frequencies"] = r.frequencies;
    summary["frequencies_from"] = source;
    if (r.gains.K4.size() == 0 && r.status == sfd::design::DesignStatus::ForcedStop) {
      std::fprintf(stderr, "sfd-design: %s; nothing written\n", r.message.c_str());
      summary["error"] = r.message;
      if (!a.summary_json.empty()) sfd::app::write_output(a.summary_json, summary.dump(2) + "\n");
      return stopped_status();
    }
    if (r.gains.K4.size() == 0) {
      std::fprintf(stderr, "sfd-design: error: no feasible design (%s)\n", r.message.c_str());
      return fail("no feasible design (" + r.message + ")");
    }
    const std::vector<std::string> identification_warnings = seen ? seen->warnings : std::vector<std::string>{};
    sfd::app::print_j_figures(r, o, identification_warnings);
    summary["j_design"] = sfd::app::j_design_summary(r, o);
    // Every output's notches cost the search freedom: say what one block per frequency reaches.
    if (o.notches == sfd::design::NotchReach::EveryOutput && config.plant.p() > 1 && !o.frequencies.empty() &&
        r.status != sfd::design::DesignStatus::ForcedStop) {
      auto one = o;
      one.notches = sfd::design::NotchReach::OneCombination;
      one.progress = nullptr;
      const auto alt = sfd::design::design_observer(sfd::nominal_model(config.plant), config.sample_time, one);
      if (alt.gains.K4.size() > 0 && alt.index.J < r.index.J) {
        std::printf("note: one block per frequency (--notches one-combination) reaches J = %.6f, nulling the "
                    "frequencies in one combination of the outputs only\n", alt.index.J);
        summary["j_design"]["one_combination_J"] = alt.index.J;
      }
    }
    summary["identification_warnings"] = identification_warnings;

    sfd::app::OutputSet outputs;  // committed together at the end
    sfd::design::DesignReport shown = r;  // what is written and plotted
    nlohmann::json detection;             // the gains file's "detection" record
    const std::string stem = plot_stem(a.output);
    const bool stopped_early = r.status == sfd::design::DesignStatus::ForcedStop;
    if (a.objective == "detection" && stopped_early)
      std::printf("note: %s before the detection design; writing the J design found so far\n", stopped_word());
    if (a.objective == "detection" && !stopped_early &&
        !detection_stage(config, a, r, o, shown, detection, summary, outputs, stem))
      return fail(summary["error"]);
    shown.warnings.insert(shown.warnings.begin(), identification_warnings.begin(), identification_warnings.end());
    write_design(config, a, r, o, shown, detection, seen, stem, outputs, summary);
    print_residual_plots(summary["outputs"]);
    summary["interrupted"] = shown.status == sfd::design::DesignStatus::ForcedStop;
    summary["max_time_reached"] = out_of_time && !stopped_by;
    if (!a.summary_json.empty()) outputs.write(a.summary_json, summary.dump(2) + "\n");
    outputs.commit();  // the gains, header, plots and summary together
    // Stopped by a signal: the shell's status for it (130 for SIGINT, 143 for SIGTERM); by --max-time: 5.
    if (shown.status == sfd::design::DesignStatus::ForcedStop)
      std::fprintf(stderr, "sfd-design: %s; the best design so far is written\n", stopped_word());
    return shown.status == sfd::design::DesignStatus::ForcedStop ? stopped_status() : status(ExitCode::Done);
  } catch (const sfd::Error& e) {
    progress.reset();
    std::fputs(sfd::app::error_line("sfd-design", e.what()).c_str(), stderr);
    return stopped_by || out_of_time ? stopped_status() : status(ExitCode::BadInput);  // stopped during identification
  } catch (const std::exception& e) {
    progress.reset();
    std::fputs(sfd::app::error_line("sfd-design", e.what()).c_str(), stderr);
    return status(ExitCode::Unexpected);
  }
}
