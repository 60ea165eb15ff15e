// sfd-simulate: simulate a sandwich plant with backlash under fault scenarios,
// run the configured observers, write residual CSVs and print alarm rates.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <exception>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "sfd/error.hpp"
#include "sfd/error_dynamics.hpp"
#include "sfd/plant.hpp"
#include "sfd/stability.hpp"
#include "sfd_app/arguments.hpp"
#include "sfd_app/calibration.hpp"
#include "sfd_app/config.hpp"
#include "sfd_app/csv.hpp"
#include "sfd_app/output_file.hpp"
#include "sfd_app/monte_carlo.hpp"
#include "sfd_app/onsets.hpp"
#include "sfd_app/recorded.hpp"
#include "sfd_app/plots.hpp"
#include "sfd_app/progress.hpp"
#include "sfd_app/simulation.hpp"
#include "sfd_app/summary.hpp"

using sfd::app::ExitCode;
using sfd::app::status;

namespace {

/// A rate in percent for a table, or "-" where it has no samples to count.
std::string percent(double rate) {
  if (std::isnan(rate)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.2f%%", 100 * rate);
  return b;
}

/// Where false alarms are a fault's residual still settling: each observer's
/// longest tail and the false alarms inside the tails, when there are any.
void print_tails(std::FILE* out, const std::vector<sfd::app::ObserverEvaluation>& observers, std::size_t consecutive,
                 std::size_t recovery) {
  std::size_t needed = 0;  // what the faults' own residual needs (fault_tail), where false alarms fall in it
  for (const auto& o : observers)
    if (o.fault_tail_false_alarms > 0) needed = std::max(needed, o.fault_tail);
  if (needed > recovery) {
    std::fprintf(out, "  fault tails: samples after a fault ends that its own residual (noise-free, nominal model) stays "
                      "above r_t/2, and the false alarms in them:");
    for (const auto& o : observers)
      std::fprintf(out, " %s %zu (%zu of %zu);", o.name.c_str(), o.fault_tail, o.fault_tail_false_alarms,
                   o.rates.false_alarms);
    std::fprintf(out, " the recovery window is %zu, so false alarms there are the fault settling (a window of %zu, "
                      "\"recovery\" or --recovery, leaves them out)\n", recovery, needed);
  }
  std::size_t longest = 0;
  for (const auto& o : observers)
    if (o.tail_false_alarms > 0) longest = std::max(longest, o.longest_tail);
  if (longest == 0) return;
  std::fprintf(out, "  tails: fault-free samples after a fault until %zu quiet in a row, and the false alarms in them:", consecutive);
  for (const auto& o : observers)
    std::fprintf(out, " %s %zu (%zu of %zu);", o.name.c_str(), o.longest_tail, o.tail_false_alarms, o.rates.false_alarms);
  std::fprintf(out, " a recovery window of %zu (\"recovery\" or --recovery) leaves them out\n", longest);
}

/// The evaluation table: one row per observer (threshold, rates, ρ(Ã), delays
/// of every fault event), the references, missed per fault, the outputs.
void print_evaluation(std::FILE* out, const std::string& heading,
                      const std::vector<sfd::app::ObserverEvaluation>& observers,
                      const std::vector<std::string>& fault_names, const std::vector<sfd::app::ReferenceRates>& references,
                      std::size_t consecutive, std::size_t recovery, double sample_time, const std::string& outputs) {
  std::fprintf(out, "%s\n", heading.c_str());
  std::fprintf(out, "  %-16s %10s %9s %9s %9s", "observer", "threshold", "missed", "false", "rho(A~)");
  const auto& events = observers.front().events;
  for (const auto& e : events) {
    const std::string head = fault_names[e.channel] + "@" + std::to_string(e.onset);
    std::fprintf(out, "  %14s", head.c_str());
  }
  std::fprintf(out, "\n");
  for (const auto& o : observers) {
    std::fprintf(out, "  %-16s %10.4g %9s %9s %9.6f", o.name.c_str(), o.threshold, percent(o.rates.missed_rate()).c_str(),
                 percent(o.rates.false_rate()).c_str(), o.spectral_radius);
    for (const auto& e : o.events) {
      std::string d = e.detected ? std::to_string(e.delay()) : "-";
      d += " / ";
      d += e.confirmed ? std::to_string(e.confirmed_delay()) : "-";
      std::fprintf(out, "  %14s", d.c_str());
    }
    std::fprintf(out, "\n");
  }
  for (const auto& ref : references)
    std::fprintf(out, "  %-16s %10s %8.2f%% %8.2f%%   (reference)\n", ref.label.c_str(), "", ref.missed, ref.false_alarms);
  const auto& r0 = observers.front().rates;
  if (r0.faulty == 0) std::fprintf(out, "  missed: - (no faulty sample after the transient)\n");
  if (r0.fault_free == 0) std::fprintf(out, "  false: - (no fault-free sample counted)\n");
  if (!events.empty())
    std::fprintf(out, "  delays: samples from onset to the first alarm / to the first of %zu alarms in a row (T = %g s)\n",
                 consecutive, sample_time);
  if (fault_names.size() > 1) {
    std::fprintf(out, "  missed per fault:");
    for (const auto& o : observers) {
      std::fprintf(out, " %s", o.name.c_str());
      for (std::size_t j = 0; j < fault_names.size(); ++j) {
        // A fault absent from the run has no faulty sample to miss: no rate, not 0/0.
        const double missed = o.channel_missed[j];
        if (std::isnan(missed)) std::fprintf(out, "%s%s -", j ? ", " : " (", fault_names[j].c_str());
        else std::fprintf(out, "%s%s %.1f%%", j ? ", " : " (", fault_names[j].c_str(), 100 * missed);
      }
      std::fprintf(out, ");");
    }
    std::fprintf(out, "\n");
  }
  print_tails(out, observers, consecutive, recovery);
  std::fprintf(out, "  %s\n", outputs.c_str());
}

/// The alarm events of each observer (no ground truth needed): alarm samples,
/// events, confirmed events and when the first ones were confirmed.
void print_alarm_events(std::FILE* out, const std::vector<sfd::app::ObserverEvaluation>& observers,
                        std::size_t consecutive, double sample_time) {
  std::fprintf(out, "  alarm events: one starts at an alarm, is confirmed by %zu alarms in a row, clears after %zu quiet samples\n",
               consecutive, consecutive);
  std::fprintf(out, "  %-16s %10s %18s %8s %10s   %s\n", "observer", "threshold", "alarm samples", "events", "confirmed",
               "first confirmed at [s]");
  for (const auto& o : observers) {
    const auto& e = o.alarm_events;
    char samples[48];
    if (e.evaluated == 0) std::snprintf(samples, sizeof samples, "- (none evaluated)");
    else std::snprintf(samples, sizeof samples, "%.2f%% (%zu)", 100.0 * double(e.alarm_samples) / double(e.evaluated), e.alarm_samples);
    std::string first;
    for (std::size_t i = 0; i < e.confirmed.size() && i < 5; ++i) {
      char t[32];
      std::snprintf(t, sizeof t, "%s%.3f", i ? ", " : "", double(e.confirmed[i].confirmed_at) * sample_time);
      first += t;
    }
    if (e.confirmed_events > 5) first += ", ...";
    if (first.empty()) first = "-";
    std::fprintf(out, "  %-16s %10.4g %18s %8zu %10zu   %s\n", o.name.c_str(), o.threshold, samples, e.events,
                 e.confirmed_events, first.c_str());
  }
}

/// What a recovery window leaves out, for the headings ("" without one).
std::string recovery_text(const sfd::app::Config& c) {
  return c.recovery > 0 ? "; the " + std::to_string(c.recovery) + " samples after each fault not counted" : "";
}

void print_run(const sfd::app::Config& c, const sfd::app::StreamedRun& run, const std::string& csv,
               const std::string& svg, std::size_t consecutive) {
  const auto& r0 = run.observers.front().rates;
  char heading[400];
  std::snprintf(heading, sizeof heading, "scenario %s: seed %llu, samples %d..%d evaluated (%zu faulty, %zu fault-free%s)",
                run.scenario.c_str(), static_cast<unsigned long long>(run.seed), c.transient, c.samples - 1, r0.faulty,
                r0.fault_free, recovery_text(c).c_str());
  print_evaluation(stdout, heading, run.observers, c.fault_names, c.scenario(run.scenario).references, consecutive, std::size_t(c.recovery),
                   c.sample_time, "residuals: " + csv + ", plot: " + svg);
}

/// The Monte Carlo table of one scenario under its heading line.
/// "mean [min, max] p95" of a statistic; "- (in no run)" where no run gave a value
/// (a delay to a confirmation no run reached, a rate without samples): never "nan".
std::string stats_text(const sfd::app::Stats& s) {
  if (s.count == 0 || !std::isfinite(s.mean)) return "- (in no run)";
  char b[96];
  std::snprintf(b, sizeof b, "%.2f [%.2f, %.2f] %.2f", s.mean, s.min, s.max, s.p95);
  return b;
}

void print_monte_carlo(const std::string& heading, const std::vector<sfd::app::ObserverStats>& st, std::size_t consecutive,
                       std::size_t runs) {
  std::printf("%s\n", heading.c_str());
  std::printf("  %-16s %-34s %-34s\n", "observer", "missed %: mean [min, max] p95", "false %: mean [min, max] p95");
  const auto& fmt = stats_text;
  for (const auto& s : st) {
    std::printf("  %-16s %-34s %-34s\n", s.name.c_str(), fmt(s.missed).c_str(), fmt(s.false_alarms).c_str());
    for (std::size_t e = 0; e < s.events.size(); ++e)
      std::printf("    %-14s delay %s, %zu in a row %s (samples; no alarm in %zu, not confirmed in %zu, masked "
                  "in %zu of %zu runs)\n",
                  s.events[e].c_str(), fmt(s.delay[e]).c_str(), consecutive, fmt(s.confirmed[e]).c_str(),
                  s.undetected[e], s.unconfirmed[e], s.masked[e], runs);
  }
}

void run_monte_carlo(const sfd::app::Config& c, const sfd::app::Scenario& sc, std::uint64_t first, std::size_t runs,
                     unsigned threads, bool random_phases, std::size_t consecutive,
                     sfd::app::MonteCarloSummaryWriter* summary, const std::string& setup_fingerprint) {
  sfd::app::MonteCarloOptions o;
  for (std::size_t i = 0; i < runs; ++i) o.seeds.push_back(first + i);
  if (first + (runs - 1) < first) throw sfd::Error("--seed", "the run seeds would pass 2^64 - 1");
  o.threads = threads;
  o.random_phases = random_phases;
  o.consecutive = consecutive;
  if (summary) {
    summary->begin_scenario({sc.name, c.fault_names, setup_fingerprint, consecutive, random_phases, std::size_t(c.samples)});
    o.on_run = [&](const sfd::app::RunRecord& r) { summary->add_run(r); };
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::optional<sfd::app::Progress> progress(std::in_place, "sfd-simulate", false);
  o.progress = [&](std::size_t done, std::size_t total) {
    progress->update("Monte Carlo, scenario " + sc.name + ": " + std::to_string(done) + "/" + std::to_string(total) +
                         " runs", double(done) / double(total));
  };
  const auto st = sfd::app::monte_carlo(c, sc, o);
  progress.reset();
  if (summary) summary->end_scenario(st);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  char heading[400];
  std::snprintf(heading, sizeof heading, "scenario %s: %zu runs, seeds %llu..%llu%s, %.2f s", sc.name.c_str(), runs,
                static_cast<unsigned long long>(first), static_cast<unsigned long long>(first + runs - 1),
                random_phases ? ", random disturbance phases" : "", secs);
  print_monte_carlo(heading + recovery_text(c), st, consecutive, runs);
}

/// --monte-carlo with --random-onsets: every scenario in `sets` onset sets
/// (monte_carlo.hpp's random_onsets); the statistics over the sets, and their record.
nlohmann::json run_random_onsets(const sfd::app::Config& c, const std::vector<std::string>& scenarios,
                                 std::uint64_t first, std::size_t runs, int sets, unsigned threads,
                                 std::size_t consecutive) {
  sfd::app::MonteCarloOptions o;
  for (std::size_t i = 0; i < runs; ++i) o.seeds.push_back(first + i);
  if (first + (runs - 1) < first) throw sfd::Error("--seed", "the run seeds would pass 2^64 - 1");
  o.threads = threads;
  o.consecutive = consecutive;
  std::vector<sfd::app::RandomOnsetEvaluation> table;
  for (const auto& name : scenarios) {
    const auto& sc = c.scenario(name);
    const auto t0 = std::chrono::steady_clock::now();
    std::optional<sfd::app::Progress> progress(std::in_place, "sfd-simulate", false);
    o.progress = [&](std::size_t done, std::size_t total) {
      progress->update("random onsets, scenario " + sc.name + ": " + std::to_string(done) + "/" +
                           std::to_string(total) + " runs", double(done) / double(total));
    };
    table.push_back({sc, sfd::app::random_onsets(c, sc, sets, o)});
    progress.reset();
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto range = sfd::app::onset_shifts(sc, c);
    const std::string shifts = range.empty() ? "none: no fault"
                               : sc.onset_draw == sfd::app::Scenario::OnsetDraw::EachFault
                                   ? "each fault at an onset of its own"
                                   : std::to_string(range.low) + ".." + std::to_string(range.high);
    std::printf("scenario %s at %d random onset sets (shifts %s) x seeds %llu..%llu, drawn disturbance phases, %.2f s%s\n",
                sc.name.c_str(), sets, shifts.c_str(),
                static_cast<unsigned long long>(first), static_cast<unsigned long long>(first + runs - 1), secs,
                recovery_text(c).c_str());
    std::printf("  %-16s %-34s %s\n", "observer", "missed %: mean [min, max] p95", "false %: mean [min, max] p95");
    for (const auto& ob : table.back().observers)
      std::printf("  %-16s %-34s %s\n", ob.name.c_str(), stats_text(ob.missed_stats).c_str(),
                  stats_text(ob.false_stats).c_str());
  }
  std::printf("statistics over the onset sets of each set's mean over the seeds\n");
  return sfd::app::random_onsets_record(table);
}

/// --merge: the statistics of Monte Carlo summaries taken together.
void merge_summaries(const std::vector<std::string>& files, const std::string& summary_json) {
  std::vector<std::filesystem::path> paths(files.begin(), files.end());
  for (const auto& p : paths) sfd::app::check_not_input(summary_json, p, "--summary-json");
  const auto merged = sfd::app::merge_monte_carlo(paths);
  std::optional<sfd::app::MonteCarloSummaryWriter> out;
  if (!summary_json.empty()) {
    auto head = sfd::app::summary_head("sfd-simulate");
    head["mode"] = "monte_carlo_merged";
    head["merged_from"] = files;
    out.emplace(summary_json, head);
  }
  for (const auto& m : merged) {
    const auto st = m.summary.stats();
    if (out) {  // the statistics, not the runs again
      out->begin_scenario(m.setup);
      out->end_scenario(st);
    }
    const std::string heading = "scenario " + m.setup.scenario + ": " + std::to_string(m.summary.runs()) +
                                " runs, seeds " + sfd::app::seed_ranges(m.seeds) +
                                (m.setup.random_phases ? ", random disturbance phases" : "") + ", merged from " +
                                std::to_string(m.files.size()) + " summaries";
    print_monte_carlo(heading, st, m.setup.consecutive, m.summary.runs());
  }
  if (out) out->finish();
}

}  // namespace

int main(int argc, char** argv) {
  sfd::app::SimulateArguments a;
  const auto parsed = sfd::app::parse_simulate_arguments(argc, argv, a);
  if (!parsed.run()) {
    std::fputs(parsed.message.c_str(), parsed.exit_code == 0 ? stdout : stderr);
    return parsed.exit_code;
  }
  sfd::app::install_cleanup_handlers();
  const std::size_t consecutive = a.consecutive;
  auto& scenarios = a.scenarios;

  try {
    if (a.summary_json == "-" || a.recorded_out == "-") sfd::app::keep_stdout_for_data();
    if (!a.merge.empty()) {
      merge_summaries(a.merge, a.summary_json);
      return status(ExitCode::Done);
    }
    sfd::app::Config config = sfd::app::load_config(a.config);
    for (const auto& name : a.disabled) config.disable_disturbance(name);
    if (a.rms_window) config.rms_window = *a.rms_window;
    if (a.recovery) config.recovery = *a.recovery;
    for (const auto& [name, file] : a.observers) sfd::app::add_observer_from_file(config, name, file);
    // No output over a file this command reads (the configuration, its CSV signals,
    // gains files, the log), checked before any work.
    std::vector<std::filesystem::path> read = config.files_read();
    for (const auto& [name, file] : a.observers) read.push_back(file);
    if (!a.recorded.empty()) read.push_back(a.recorded);
    if (!a.thresholds_file.empty()) read.push_back(a.thresholds_file);
    const auto check_outputs = [&](const std::vector<std::filesystem::path>& outputs) {
      sfd::app::check_distinct_outputs(outputs);
      for (const auto& out : outputs)
        for (const auto& in : read) sfd::app::check_not_input(out, in, "the output");
    };
    if (const auto note = sfd::app::mu_l_note(config); !note.empty()) std::fprintf(stderr, "sfd-simulate: %s\n", note.c_str());
    // An unstable observer still runs (its residual shows how it fails), but loudly.
    std::vector<std::string> warnings;
    for (const auto& o : config.observers) {
      const double rho = sfd::spectral_radius(sfd::error_dynamics(sfd::nominal_model(config.plant), o.gains).A);
      if (sfd::strictly_stable(rho)) continue;
      char w[300];
      std::snprintf(w, sizeof w, "observer '%s': rho(A~) = %.6g >= 1 on this plant: its error grows without bound, so "
                    "its alarms say nothing about faults", o.name.c_str(), rho);
      warnings.push_back(w);
      std::fprintf(stderr, "sfd-simulate: warning: %s\n", w);
    }
    if (a.check) {
      for (const auto& name : scenarios) config.scenario(name);
      std::printf("%s: ok (%lld states, %lld output(s), %zu scenario(s), %zu observer(s))\n", a.config.c_str(),
                  static_cast<long long>(config.plant.n()), static_cast<long long>(config.plant.p()),
                  config.scenarios.size(), config.observers.size());
      if (!a.summary_json.empty()) {
        auto j = sfd::app::summary_head("sfd-simulate");
        j["mode"] = "check";
        j["config"] = a.config;
        j["warnings"] = warnings;
        j["states"] = config.plant.n();
        j["outputs"] = config.plant.p();
        for (const auto& s : config.scenarios) j["scenarios"].push_back(s.name);
        for (const auto& o : config.observers) j["observers"].push_back(o.name);
        check_outputs({a.summary_json});
        sfd::app::write_output(a.summary_json, j.dump(2) + "\n");
      }
      return status(ExitCode::Done);
    }
    if (!a.recorded.empty()) {
      if (scenarios.size() > 1)
        throw sfd::Error("--scenario", "--recorded takes the thresholds of one scenario, " +
                                           std::to_string(scenarios.size()) + " given");
      if ((!scenarios.empty() || a.seed) && (a.threshold || !a.thresholds_file.empty()))
        throw sfd::Error(a.seed ? "--seed" : "--scenario", "sets the thresholds by the scenario's rule; --threshold or "
                                                           "--thresholds gives them instead");
      const auto thresholds = sfd::app::log_thresholds(config, a.thresholds_file, a.threshold,
                                                       scenarios.empty() ? "" : scenarios.front(),
                                                       a.seed.value_or(config.noise_seed));
      sfd::app::RecordedOptions ro;
      static_cast<sfd::app::LogColumns&>(ro) = sfd::app::log_columns(a);
      ro.thresholds = thresholds.values;
      ro.transient = std::size_t(config.transient);
      ro.rms_window = config.rms_window;
      ro.recovery = std::size_t(config.recovery);
      ro.consecutive = consecutive;
      const std::filesystem::path out_dir(a.out_dir);
      const std::filesystem::path csv = a.recorded_out.empty() ? out_dir / "recorded.csv" : std::filesystem::path(a.recorded_out);
      const std::filesystem::path svg = out_dir / "recorded.svg";
      std::vector<std::filesystem::path> written{csv, svg};
      if (!a.summary_json.empty()) written.push_back(a.summary_json);
      check_outputs(written);
      sfd::app::OutputSet files;  // residuals, plot and summary together, or none
      const auto sum = sfd::app::run_recorded(config, a.recorded, files.add(csv), ro);
      files.write(svg, sfd::app::render_svg(sum.plot));
      const std::string shown_input = a.recorded == "-" ? "standard input" : a.recorded;
      const std::string shown_csv = csv == "-" ? std::string("standard output") : csv.string();
      const std::string outputs = "residuals: " + shown_csv + ", plot: " + svg.string();
      const bool rates = !a.fault_columns.empty();
      char heading[600];
      const std::string statistic = config.rms_window > 1 ? ", on the moving RMS of |r|" : "";
      if (!rates) {
        std::snprintf(heading, sizeof heading, "recorded %s: %zu samples, %d..%zu evaluated; thresholds: %s%s",
                      shown_input.c_str(), sum.rows, config.transient, sum.rows == 0 ? 0 : sum.rows - 1,
                      thresholds.source.c_str(), statistic.c_str());
        std::printf("%s\n", heading);
        print_alarm_events(stdout, sum.observers, consecutive, config.sample_time);
        std::printf("  no --fault-columns: no missed or false rates (no ground truth)\n  %s\n", outputs.c_str());
      } else {
        const auto& r0 = sum.observers.front().rates;
        std::snprintf(heading, sizeof heading,
                      "recorded %s: %zu samples, %d..%zu evaluated (%zu faulty, %zu fault-free%s); thresholds: %s%s",
                      shown_input.c_str(), sum.rows, config.transient, sum.rows == 0 ? 0 : sum.rows - 1, r0.faulty,
                      r0.fault_free, recovery_text(config).c_str(), thresholds.source.c_str(), statistic.c_str());
        print_evaluation(stdout, heading, sum.observers, a.fault_columns, {}, consecutive, std::size_t(config.recovery),
                         config.sample_time, outputs);
        print_alarm_events(stdout, sum.observers, consecutive, config.sample_time);
      }
      if (!a.summary_json.empty()) {
        auto j = sfd::app::summary_head("sfd-simulate");
        j["mode"] = "recorded";
        j["config"] = a.config;
        j["input"] = shown_input;
        j["samples"] = sum.rows;
        j["transient"] = config.transient;
        j["consecutive"] = consecutive;
        j["rms_window"] = config.rms_window;
        j["recovery"] = config.recovery;
        j["thresholds_from"] = thresholds.source;
        j["fault_columns"] = a.fault_columns;
        for (const auto& o : sum.observers) {
          nlohmann::json r;
          if (rates) {
            r = sfd::app::evaluation_record(o, a.fault_columns);
          } else {  // no ground truth: no rates to report
            r = {{"name", o.name}, {"threshold", o.threshold}, {"rho", o.spectral_radius}};
          }
          r["alarm_events"] = sfd::app::alarm_events_record(o.alarm_events);
          j["observers"].push_back(r);
        }
        j["outputs"] = {{"residuals", shown_csv}, {"plot", svg.string()}};
        j["warnings"] = warnings;
        files.write(a.summary_json, j.dump(2) + "\n");
      }
      files.commit();
      return status(ExitCode::Done);
    }
    if (scenarios.empty())
      for (const auto& s : config.scenarios) scenarios.push_back(s.name);
    const std::uint64_t used_seed = a.seed.value_or(config.noise_seed);
    if (a.monte_carlo_runs > 0 && a.random_onsets > 0) {
      auto j = sfd::app::summary_head("sfd-simulate");
      j["mode"] = "random_onsets";
      j["config"] = a.config;
      j["onset_sets"] = a.random_onsets;
      j["first_seed"] = used_seed;
      j["runs"] = a.monte_carlo_runs;
      j["warnings"] = warnings;
      if (!a.summary_json.empty()) check_outputs({a.summary_json});
      j["scenarios"] = run_random_onsets(config, scenarios, used_seed, a.monte_carlo_runs, a.random_onsets, a.threads,
                                         consecutive);
      if (!a.summary_json.empty()) sfd::app::write_output(a.summary_json, j.dump(2) + "\n");
      return status(ExitCode::Done);
    }
    if (a.monte_carlo_runs > 0) {
      std::ifstream text_in(a.config, std::ios::binary);  // read whole by load_config already: bounded
      const std::string text{std::istreambuf_iterator<char>(text_in), std::istreambuf_iterator<char>()};
      const std::string setup = sfd::app::setup_fingerprint(config, text, a.disabled);
      std::optional<sfd::app::MonteCarloSummaryWriter> summary;
      if (!a.summary_json.empty()) check_outputs({a.summary_json});
      if (!a.summary_json.empty()) {
        auto head = sfd::app::summary_head("sfd-simulate");
        head["config"] = a.config;
        head["warnings"] = warnings;
        summary.emplace(a.summary_json, head);
      }
      for (const auto& name : scenarios)
        run_monte_carlo(config, config.scenario(name), used_seed, a.monte_carlo_runs, a.threads, a.random_phases,
                        consecutive, summary ? &*summary : nullptr, setup);
      if (summary) summary->finish();
      return status(ExitCode::Done);
    }
    nlohmann::json runs = nlohmann::json::array();
    std::vector<std::filesystem::path> written;  // per scenario its CSV, then its plot
    for (const auto& name : scenarios) {
      config.scenario(name);  // every name known before any run
      for (const char* ext : {".csv", ".svg"}) written.push_back(std::filesystem::path(a.out_dir) / (name + ext));
    }
    if (!a.summary_json.empty()) written.push_back(a.summary_json);
    check_outputs(written);
    // Every scenario's CSV and plot and the summary are committed together: a
    // failure on the way leaves the old folder, not a mix of two runs.
    sfd::app::OutputSet files;
    for (std::size_t i = 0; i < scenarios.size(); ++i) {
      const std::string& name = scenarios[i];
      const auto& sc = config.scenario(name);
      const auto& csv = written[2 * i];
      const auto& svg = written[2 * i + 1];
      const auto run = sfd::app::simulate_to_file(config, sc, used_seed, consecutive, files.add(csv), a.with_disturbances);
      files.write(svg, sfd::app::render_svg(run.plot));
      print_run(config, run, csv.string(), svg.string(), consecutive);
      nlohmann::json r = {{"scenario", name},
                          {"seed", run.seed},
                          {"samples", config.samples},
                          {"transient", config.transient},
                          {"consecutive", consecutive},
                          {"rms_window", config.rms_window},
                          {"recovery", config.recovery},
                          {"observers", nlohmann::json::array()},
                          {"references", sfd::app::references_record(sc.references)},
                          {"outputs", {{"residuals", csv.string()}, {"plot", svg.string()}}}};
      for (const auto& o : run.observers) r["observers"].push_back(sfd::app::evaluation_record(o, config.fault_names));
      runs.push_back(r);
    }
    if (!a.summary_json.empty()) {
      auto j = sfd::app::summary_head("sfd-simulate");
      j["mode"] = "simulate";
      j["config"] = a.config;
      j["warnings"] = warnings;
      j["runs"] = runs;
      files.write(a.summary_json, j.dump(2) + "\n");
    }
    files.commit();
  } catch (const sfd::Error& e) {
    std::fputs(sfd::app::error_line("sfd-simulate", e.what()).c_str(), stderr);
    return status(ExitCode::BadInput);
  } catch (const std::exception& e) {
    std::fputs(sfd::app::error_line("sfd-simulate", e.what()).c_str(), stderr);
    return status(ExitCode::Unexpected);
  }
  return status(ExitCode::Done);
}
