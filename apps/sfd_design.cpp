// sfd-design: design the gains of a robust fault-detection observer for a
// sandwich system with backlash (docs/method.md §4): identify the dominant disturbance
// frequencies, assign them as zeros, optimise the rest, write the gains.

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <exception>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sfd/design/detection_design.hpp"
#include "sfd/design/observer_design.hpp"
#include "sfd/error.hpp"
#include "sfd/observer.hpp"
#include "sfd/spectrum.hpp"
#include "sfd_app/arguments.hpp"
#include "sfd_app/config.hpp"
#include "sfd_app/csv.hpp"
#include "sfd_app/design_setup.hpp"
#include "sfd_app/fingerprint.hpp"
#include "sfd_app/output_file.hpp"
#include "sfd_app/records.hpp"
#include "sfd_app/embedded_header.hpp"
#include "sfd_app/monte_carlo.hpp"
#include "sfd_app/plots.hpp"
#include "sfd_app/progress.hpp"
#include "sfd_app/simulation.hpp"
#include "sfd_app/summary.hpp"

using sfd::app::ExitCode;
using sfd::app::status;
using sfd::app::signal_status;

namespace {

std::atomic<bool> interrupted{false};
// SIGINT or SIGTERM asks the design to stop and keep its best so far (each
// time: one Ctrl-C may arrive twice, from a terminal and from a wrapper such as
// timeout(1) signalling its process group).
std::atomic<int> stopped_by{0};
bool on_interrupt(int sig) {
  stopped_by = sig;
  interrupted = true;
  return true;
}

using sfd::app::first_phase_seed;

/// The figures a design attained, for its frequency-response plot.
sfd::app::DesignFigures design_figures(const sfd::design::DesignResult& r) {
  return {r.index.hinf, r.index.hminus, r.index.J, r.limit.value, r.ratio, r.spectral_radius, r.no_bound.empty()};
}

/// "J* = …, J/J* = …" where J* bounds J, else why there is no bound; flags an
/// index the level-set test could not certify.
std::string bound_text(const sfd::PerformanceIndex& index, const sfd::BandExtremum& limit, double ratio,
                       const std::string& no_bound, bool with_limit) {
  char line[160];
  if (no_bound.empty() && with_limit)
    std::snprintf(line, sizeof line, "J* = %.6f, J/J* = %.7f", limit.value, ratio);
  else if (no_bound.empty())
    std::snprintf(line, sizeof line, "J/J* = %.5f", ratio);
  else
    std::snprintf(line, sizeof line, "no bound J* (%s)", no_bound.c_str());
  std::string out = line;
  if (!index.hinf.certified || !index.hminus.certified || (no_bound.empty() && !limit.certified))
    out += " [NOT certified: the level-set test failed; these are a sweep's values]";
  return out;
}

void print_warnings(const std::vector<std::string>& warnings) {
  for (const auto& w : warnings) std::fprintf(stderr, "sfd-design: warning: %s\n", w.c_str());
}

/// The mean rates and confirmed delays of every observer on one scenario, over seeds.
struct ScenarioEvaluation {
  sfd::app::Scenario scenario;
  std::vector<sfd::app::ObserverStats> observers;  ///< in the configuration's observer order
};

ScenarioEvaluation evaluate(const sfd::app::Config& c, const sfd::app::Scenario& sc,
                            const std::vector<std::uint64_t>& seeds, bool random_phases) {
  sfd::app::MonteCarloOptions mo;
  mo.seeds = seeds;
  mo.random_phases = random_phases;
  return {sc, sfd::app::monte_carlo(c, sc, mo)};
}

/// "12.34%", or "-" for a rate without samples (no faulty sample in the record, say).
std::string percent_or_dash(double rate, double samples) {
  if (samples <= 0) return "-";
  char text[32];
  std::snprintf(text, sizeof text, "%.2f%%", 100 * rate);
  return text;
}

/// Missed + false of observer i, summed over the scenarios (unrounded means).
double rate_sum(const std::vector<ScenarioEvaluation>& ev, std::size_t i) {
  double sum = 0;
  for (const auto& e : ev) sum += e.observers[i].missed.mean + e.observers[i].false_alarms.mean;
  return sum;
}

/// A table: a row per observer (and per published reference), the mean missed
/// and false rates of every scenario, their sum, and the mean delay to the first
/// of 5 alarms in a row per fault event.
void print_table(const char* title, const std::vector<ScenarioEvaluation>& ev, std::size_t seed_count) {
  if (ev.empty()) return;
  std::printf("  %-16s", title);
  for (const auto& e : ev) std::printf(" %17s", e.scenario.name.c_str());
  std::printf(" %8s  %s\n", "", "delay to 5 alarms in a row [samples]");
  std::printf("  %-16s", "observer");
  for (std::size_t s = 0; s < ev.size(); ++s) std::printf(" %8s %8s", "missed", "false");
  std::printf(" %8s ", "sum");
  for (const auto& e : ev)
    for (const auto& name : e.observers.front().events) std::printf(" %11s", name.c_str());
  std::printf("\n");
  // Published figures, when every scenario gives one under the same label.
  for (const auto& ref : ev.front().scenario.references) {
    std::vector<const sfd::app::ReferenceRates*> row;
    for (const auto& e : ev)
      for (const auto& r : e.scenario.references)
        if (r.label == ref.label) row.push_back(&r);
    if (row.size() != ev.size()) continue;
    double sum = 0;
    std::printf("  %-16s", ref.label.c_str());
    for (const auto* r : row) {
      std::printf(" %7.2f%% %7.2f%%", r->missed, r->false_alarms);
      sum += r->missed + r->false_alarms;
    }
    std::printf(" %8.2f\n", sum);
  }
  for (std::size_t i = 0; i < ev.front().observers.size(); ++i) {
    std::printf("  %-16s", ev.front().observers[i].name.c_str());
    for (const auto& e : ev) std::printf(" %7.2f%% %7.2f%%", e.observers[i].missed.mean, e.observers[i].false_alarms.mean);
    std::printf(" %8.2f ", rate_sum(ev, i));
    for (const auto& e : ev) {
      const auto& o = e.observers[i];
      for (std::size_t k = 0; k < o.events.size(); ++k) {
        char d[32];
        if (o.unconfirmed[k] == seed_count) std::snprintf(d, sizeof d, "never");
        else if (o.unconfirmed[k] > 0) std::snprintf(d, sizeof d, "%.1f (%zu -)", o.confirmed[k].mean, o.unconfirmed[k]);
        else std::snprintf(d, sizeof d, "%.1f", o.confirmed[k].mean);
        std::printf(" %11s", d);
      }
    }
    std::printf("\n");
  }
}

/// Residual CSVs and plots of every scenario at one seed, beside the gains file.
std::vector<std::string> write_residual_plots(const sfd::app::Config& c, const std::string& stem, std::uint64_t seed,
                                              sfd::app::OutputSet& outputs) {
  std::vector<std::string> written;
  for (const auto& sc : c.scenarios) {
    const std::string base = stem + "." + sc.name;
    const auto run = sfd::app::simulate_to_file(c, sc, seed, 5, outputs.add(base + ".csv"), false);
    outputs.write(base + ".svg", sfd::app::render_svg(run.plot));
    written.push_back(base + ".svg");
  }
  return written;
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

  std::optional<sfd::app::Progress> progress;  // ended before anything else goes to stderr
  nlohmann::json summary = sfd::app::summary_head("sfd-design");  // what --summary-json writes
  try {
    if (a.summary_json == "-" || a.output == "-") sfd::app::keep_stdout_for_data();
    for (const auto& output : {a.output, a.header, a.summary_json})
      if (!output.empty()) sfd::app::check_not_input(output, a.config, "the output");
    const auto config = sfd::app::load_config(a.config);
    summary["config"] = a.config;
    const auto& d = config.design;
    const double T = config.sample_time;
    sfd::design::DesignOptions o;
    o.method = (a.method.empty() ? d.method : a.method) == "gain" ? sfd::design::DesignMethod::GainSpace
                                                               : sfd::design::DesignMethod::PoleSpace;
    o.starts = a.starts.value_or(d.starts);
    o.seed = a.seed.value_or(d.seed);
    o.rho_max = a.rho_max.value_or(d.rho_max);
    o.max_evaluations = a.max_evaluations.value_or(d.max_evaluations);
    o.fault_band = a.fault_band.empty() ? d.fault_band
                                        : sfd::FrequencyBand{a.fault_band[0], a.fault_band[1]};
    o.disturbance_band = a.disturbance_band.empty() ? d.disturbance_band
                                                    : sfd::FrequencyBand{a.disturbance_band[0],
                                                                         a.disturbance_band[1]};
    o.fault_band.validate(T, "fault_band");
    std::string source = "given";
    o.frequencies = !a.frequencies.empty() ? a.frequencies : d.frequencies;
    std::optional<sfd::app::Identification> seen;
    if (o.frequencies.empty()) {
      seen = sfd::app::identify(config, d.identify_with, a.peaks.value_or(d.peaks), o.fault_band, &interrupted);
      o.frequencies = seen->frequencies;
      source = "identified from the fault-free residual of '" + seen->observer + "'";
    }
    o.stop = &interrupted;
    std::optional<sfd::app::Progress> progress(std::in_place, "sfd-design", a.quiet);
    o.progress = [&](const sfd::design::DesignProgress& p) {
      char line[160];
      std::snprintf(line, sizeof line, "J design: start %d/%d, %d evaluations, best J/J* %.6f", p.start, p.starts,
                    p.evaluations, p.best_ratio);
      progress->update(line, double(p.start - 1) / p.starts);
    };
    const auto r = sfd::design::design_observer(sfd::nominal_model(config.plant), T, o);
    progress.reset();

    std::printf("frequencies: ");
    for (std::size_t i = 0; i < r.frequencies.size(); ++i) std::printf("%s%.4f", i ? ", " : "", r.frequencies[i]);
    std::printf(" rad/s (%s)\n", source.c_str());
    summary["frequencies"] = r.frequencies;
    summary["frequencies_from"] = source;
    std::printf("method: %s-space, %d start(s), seed %llu: %s, %d evaluations, %.3f s\n",
                sfd::design::to_string(r.method), o.starts, static_cast<unsigned long long>(o.seed),
                sfd::design::to_string(r.status), r.evaluations, r.seconds);
    if (!r.message.empty()) std::printf("note: %s\n", r.message.c_str());
    if (r.gains.K1.size() == 0 || r.gains.K4.size() == 0) {
      std::fprintf(stderr, "sfd-design: error: no feasible design (%s)\n", r.message.c_str());
      summary["error"] = "no feasible design (" + r.message + ")";
      if (!a.summary_json.empty()) sfd::app::write_output(a.summary_json, summary.dump(2) + "\n");
      return status(ExitCode::NoDesign);
    }
    std::printf("J = %.6f (H-inf,F %.6f at %.4f rad/s, H-,F %.6f at %.4f rad/s), %s\n", r.index.J,
                r.index.hinf.value, r.index.hinf.omega, r.index.hminus.value, r.index.hminus.omega,
                bound_text(r.index, r.limit, r.ratio, r.no_bound, true).c_str());
    std::vector<std::string> identification_warnings;
    if (seen) identification_warnings = seen->warnings;
    print_warnings(identification_warnings);
    print_warnings(r.warnings);
    std::printf("rho(A~) = %.6f (rho_max %.6g)\n", r.spectral_radius, o.rho_max);
    summary["j_design"] = {{"method", sfd::design::to_string(r.method)},
                           {"status", sfd::design::to_string(r.status)},
                           {"message", r.message},
                           {"evaluations", r.evaluations},
                           {"seconds", r.seconds},
                           {"J", r.index.J},
                           {"H_inf_F", sfd::app::extremum_record(r.index.hinf)},
                           {"H_minus_F", sfd::app::extremum_record(r.index.hminus)},
                           {"J_star", sfd::app::extremum_record(r.limit)},
                           {"J_star_bound", r.no_bound.empty() ? nlohmann::json(true) : nlohmann::json(r.no_bound)},
                           {"J_over_J_star", r.no_bound.empty() ? nlohmann::json(r.ratio) : nlohmann::json()},
                           {"rho", r.spectral_radius},
                           {"rho_max", o.rho_max},
                           {"warnings", r.warnings}};
    summary["identification_warnings"] = identification_warnings;

    const auto model = sfd::nominal_model(config.plant);
    sfd::app::OutputSet outputs;  // committed together at the end
    sfd::design::DesignResult shown = r;  // what is written and plotted
    nlohmann::json detection_record;
    std::string stem = a.output;  // plots go beside the gains file
    if (stem.size() > 5 && stem.compare(stem.size() - 5, 5, ".json") == 0) stem.resize(stem.size() - 5);
    std::vector<std::string> residual_plots;
    std::uint64_t residual_seed = 0;
    const bool stopped_early = r.status == sfd::design::DesignStatus::ForcedStop;
    if (a.objective == "detection" && stopped_early)
      std::printf("note: interrupted before the detection design; writing the J design found so far\n");
    if (a.objective == "detection" && !stopped_early) {
      sfd::app::Config noise_free = config;  // for expected training: output noise at its mean
      auto expected_over = a.train_noise == "expected" ? sfd::app::output_noise_only(noise_free) : std::nullopt;
      if (a.train_noise == "expected" && !expected_over) {
        std::printf("note: a random disturbance drives the plant, so training uses noise seeds %s instead of the "
                    "expectation over output noise\n",
                    sfd::app::seed_ranges(a.train_seeds).c_str());
        sfd::app::check_disjoint_seeds(a.train_seeds, a.eval_seeds);
      }
      const std::vector<std::uint64_t> train_seeds = expected_over ? std::vector<std::uint64_t>{} : a.train_seeds;
      if (a.train_phases > 1)
        for (auto s : a.eval_seeds)
          if (s >= first_phase_seed && s < first_phase_seed + std::uint64_t(a.train_phases - 1))
            throw sfd::Error("--eval-seeds", "seed " + std::to_string(s) + " also draws training phases (--train-phases "
                                                 "uses seeds " + std::to_string(first_phase_seed) + " on)");
      const auto records =
          sfd::app::training_records(expected_over ? noise_free : config, train_seeds, expected_over, a.train_phases);
      sfd::design::DetectionOptions dopt;
      dopt.frequencies = r.frequencies;
      dopt.rho_max = o.rho_max;
      dopt.starts = o.starts;
      dopt.seed = o.seed;
      dopt.max_evaluations = o.max_evaluations;
      dopt.fault_band = o.fault_band;
      dopt.disturbance_band = o.disturbance_band;
      dopt.free_zero_pairs = a.free_zero_pairs;
      dopt.stop = &interrupted;
      progress.emplace("sfd-design", a.quiet);
      dopt.progress = [&](const sfd::design::DetectionProgress& p) {
        char line[200];
        if (p.phase == 0)
          std::snprintf(line, sizeof line, "detection design, phase 1 of %d (the %d starts): %d done, %d evaluations, best %.3f",
                        1 + dopt.free_zero_pairs, p.starts, p.starts_done, p.evaluations, p.best);
        else
          std::snprintf(line, sizeof line, "detection design, phase %d of %d (free zero pair %d): %d/%d tries done, "
                        "%d evaluations, best %.3f", 1 + p.phase, 1 + dopt.free_zero_pairs, p.phase, p.starts_done,
                        p.starts, p.evaluations, p.best);
        const double within = p.starts > 0 ? double(p.starts_done) / p.starts : 0;
        progress->update(line, (p.phase + within) / (1 + dopt.free_zero_pairs));
      };
      const auto det = sfd::design::design_for_detection(model, T, records, dopt);
      progress.reset();
      std::string training = std::to_string(records.size()) + " training runs (" +
                             std::to_string(config.scenarios.size()) + " scenarios x " +
                             (a.train_phases > 1 ? std::to_string(a.train_phases) + " phase sets x " : std::string());
      if (expected_over && expected_over->empty()) {
        training += "no seed: no random disturbance)";
      } else if (expected_over) {
        training += "no seed: rates expected over the output noise, half-width";
        for (std::size_t i = 0; i < expected_over->size(); ++i) {
          char w[32];
          std::snprintf(w, sizeof w, "%s %.4g", i ? "," : "", (*expected_over)[i]);
          training += w;
        }
        training += ")";
      } else {
        training += "seeds " + sfd::app::seed_ranges(train_seeds) + ")";
      }
      std::printf("detection objective: %s, %d start(s): %s, %d evaluations, %.1f s\n", training.c_str(), dopt.starts,
                  sfd::design::to_string(det.status), det.evaluations, det.seconds);
      if (det.gains.K4.size() == 0 && det.status == sfd::design::DesignStatus::ForcedStop) {
        std::printf("note: interrupted before a detection start finished; writing the J design\n");
        shown.status = det.status;
      } else if (det.gains.K4.size() == 0) {
        std::fprintf(stderr, "sfd-design: error: no detection design (%s)\n", det.message.c_str());
        summary["error"] = "no detection design (" + det.message + ")";
        if (!a.summary_json.empty()) sfd::app::write_output(a.summary_json, summary.dump(2) + "\n");
        return status(ExitCode::NoDesign);
      } else {
        std::printf("  training: missed + false, mean over runs = %.3f points;", det.objective);
        for (std::size_t i = 0; i < det.training.size(); ++i)
          std::printf("%s %s %s/%s", i ? "," : "", records[i].label.c_str(),
                      percent_or_dash(det.training[i].missed, det.training[i].faulty).c_str(),
                      percent_or_dash(det.training[i].false_alarms, det.training[i].fault_free).c_str());
        const char* separator = "; at the target false rate, r_t:";
        for (std::size_t i = 0; i < det.training.size(); ++i)
          if (records[i].false_rate) {
            std::printf("%s %s %.5g", separator, records[i].label.c_str(), det.training[i].threshold);
            separator = ",";
          }
        std::printf("\n  notches:");
        for (std::size_t i = 0; i < det.notch_frequencies.size(); ++i)
          std::printf(" %.4f rad/s radius %.5f;", det.notch_frequencies[i], det.notch_radii[i]);
        std::printf(" %s, rho(A~) = %.6f\n", bound_text(det.index, det.limit, det.ratio, det.no_bound, false).c_str(),
                    det.spectral_radius);
        print_warnings(det.warnings);

        sfd::app::Config eval = config;
        eval.observers.push_back({"J-optimal", r.gains});
        eval.observers.push_back({"detection", det.gains});
        std::printf("evaluation: mean over seeds %s (training used %s); a delay is the mean over the runs that "
                    "confirmed the event, (n -) counts those that did not\n",
                    sfd::app::seed_ranges(a.eval_seeds).c_str(),
                    expected_over ? "no seed" : sfd::app::seed_ranges(train_seeds).c_str());
        std::vector<ScenarioEvaluation> seen_eval, unseen_eval;
        for (const auto& sc : config.scenarios) seen_eval.push_back(evaluate(eval, sc, a.eval_seeds, false));
        for (const auto& sc : config.scenarios)
          unseen_eval.push_back(evaluate(eval, sfd::app::shifted(sc, a.shift, config.samples), a.eval_seeds, true));
        print_table("seen scenarios", seen_eval, a.eval_seeds.size());
        print_table("unseen", unseen_eval, a.eval_seeds.size());
        std::printf("  unseen: the scenarios with fault onsets moved by %d samples and other disturbance phases", a.shift);
        const std::size_t last = eval.observers.size() - 1;
        if (rate_sum(seen_eval, 0) > 0 && rate_sum(unseen_eval, 0) > 0)
          std::printf("; the detection design's sum is %.1f %% of %s's (unseen %.1f %%)",
                      100 * rate_sum(seen_eval, last) / rate_sum(seen_eval, 0), eval.observers.front().name.c_str(),
                      100 * rate_sum(unseen_eval, last) / rate_sum(unseen_eval, 0));
        std::printf("\n");
        residual_plots = write_residual_plots(eval, stem, a.eval_seeds.front(), outputs);
        residual_seed = a.eval_seeds.front();
        shown.gains = det.gains;
        shown.index = det.index;
        shown.limit = det.limit;
        shown.no_bound = det.no_bound;
        shown.ratio = det.ratio;
        shown.warnings = det.warnings;
        shown.spectral_radius = det.spectral_radius;
        const auto e = sfd::error_dynamics(model, det.gains);
        shown.poles = sfd::eigenvalues(e.A);
        shown.evaluations = det.evaluations;
        shown.seconds = det.seconds;
        shown.status = det.status;
        nlohmann::json training_runs = nlohmann::json::array();
        for (std::size_t i = 0; i < det.training.size(); ++i)
          training_runs.push_back({{"label", records[i].label},
                                   {"missed_rate", det.training[i].faulty > 0 ? nlohmann::json(det.training[i].missed)
                                                                              : nlohmann::json()},
                                   {"false_rate", det.training[i].fault_free > 0
                                                      ? nlohmann::json(det.training[i].false_alarms)
                                                      : nlohmann::json()},
                                   {"threshold", det.training[i].threshold},
                                   {"target_false_rate", records[i].false_rate ? nlohmann::json(*records[i].false_rate)
                                                                               : nlohmann::json()}});
        auto tables = [&](const std::vector<ScenarioEvaluation>& ev) {
          nlohmann::json t = nlohmann::json::array();
          for (const auto& e : ev) {
            nlohmann::json obs = nlohmann::json::array();
            for (const auto& ob : e.observers) obs.push_back(sfd::app::observer_stats_record(ob));
            t.push_back({{"scenario", e.scenario.name},
                         {"observers", obs},
                         {"references", sfd::app::references_record(e.scenario.references)}});
          }
          return t;
        };
        summary["detection_design"] = {{"status", sfd::design::to_string(det.status)},
                                       {"evaluations", det.evaluations},
                                       {"seconds", det.seconds},
                                       {"training", training},
                                       {"training_objective_points", det.objective},
                                       {"training_runs", training_runs},
                                       {"notch_frequencies", det.notch_frequencies},
                                       {"notch_radii", det.notch_radii},
                                       {"J", det.index.J},
                                       {"H_inf_F", sfd::app::extremum_record(det.index.hinf)},
                                       {"H_minus_F", sfd::app::extremum_record(det.index.hminus)},
                                       {"J_star_bound", det.no_bound.empty() ? nlohmann::json(true)
                                                                             : nlohmann::json(det.no_bound)},
                                       {"J_over_J_star", det.no_bound.empty() ? nlohmann::json(det.ratio)
                                                                              : nlohmann::json()},
                                       {"rho", det.spectral_radius},
                                       {"warnings", det.warnings}};
        summary["evaluation"] = {{"seeds", a.eval_seeds},
                                 {"shift", a.shift},
                                 {"seen", tables(seen_eval)},
                                 {"unseen", tables(unseen_eval)}};
        detection_record = {{"objective", "detection"},
                            {"recovery", config.recovery},
                            {"training_noise", expected_over ? "expected" : "seeds"},
                            {"training_seeds", train_seeds},
                            {"evaluation_seeds", a.eval_seeds},
                            {"training_objective", det.objective},
                            {"notch_frequencies", det.notch_frequencies},
                            {"notch_radii", det.notch_radii}};
      }
    }
    nlohmann::json j = sfd::app::gains_record(shown.gains, config.plant, T);
    j["assigned_frequencies"] = r.frequencies;
    if (!detection_record.is_null()) j["detection"] = detection_record;
    nlohmann::json poles = nlohmann::json::array();
    for (Eigen::Index i = 0; i < shown.poles.size(); ++i) poles.push_back({shown.poles(i).real(), shown.poles(i).imag()});
    shown.warnings.insert(shown.warnings.begin(), identification_warnings.begin(), identification_warnings.end());
    j["design"] = {{"method", detection_record.is_null() ? sfd::design::to_string(r.method) : "detection"},
                   {"status", sfd::design::to_string(shown.status)},
                   {"J", shown.index.J},
                   {"J_star", shown.limit.value},
                   {"J_over_J_star", shown.no_bound.empty() ? nlohmann::json(shown.ratio) : nlohmann::json()},
                   {"J_star_bound", shown.no_bound.empty() ? nlohmann::json(true) : nlohmann::json(shown.no_bound)},
                   {"certified", shown.index.hinf.certified && shown.index.hminus.certified &&
                                     (!shown.no_bound.empty() || shown.limit.certified)},
                   {"warnings", shown.warnings},
                   {"H_inf_F", shown.index.hinf.value},
                   {"H_inf_F_omega", shown.index.hinf.omega},
                   {"H_minus_F", shown.index.hminus.value},
                   {"H_minus_F_omega", shown.index.hminus.omega},
                   {"fault_band", {o.fault_band.low, o.fault_band.high}},
                   {"disturbance_band", {o.disturbance_band->low, o.disturbance_band->high}},
                   {"rho", shown.spectral_radius},
                   {"rho_max", o.rho_max},
                   {"poles", poles},
                   {"evaluations", shown.evaluations},
                   {"seconds", shown.seconds},
                   {"seed", o.seed},
                   {"starts", o.starts}};
    outputs.write(a.output, j.dump(2) + "\n");
    std::printf("gains: %s\n", a.output.c_str());
    summary["design"] = j["design"];
    summary["outputs"]["gains"] = a.output;
    if (!a.header.empty()) {
      sfd::app::EmbeddedHeaderOptions h;
      h.origin = "Designed by sfd-design from " + a.config + " (" +
                 (a.objective == "detection" ? std::string("detection objective")
                                           : std::string(sfd::design::to_string(r.method)) + "-space") +
                 (shown.no_bound.empty() ? ", J/J* = " + std::to_string(shown.ratio) : std::string(", no bound J*")) +
                 ").";
      outputs.write(a.header, sfd::app::embedded_observer_header(config.plant, T, shown.gains, h));
      std::printf("header: %s\n", a.header.c_str());
      summary["outputs"]["header"] = a.header;
    }
    const sfd::app::FrequencyPlotStyle style{a.frequency_axis == "log", a.magnitude == "db"};
    const auto e = sfd::error_dynamics(model, shown.gains);
    outputs.write(
        stem + ".response.svg",
        sfd::app::render_svg(sfd::app::response_figure(sfd::disturbance_channel(e), sfd::fault_channel(e), T,
                                                       o.fault_band, design_figures(shown), style)));
    std::printf("plots: %s.response.svg", stem.c_str());
    summary["outputs"]["plots"].push_back(stem + ".response.svg");
    if (seen) {
      outputs.write(
          stem + ".spectrum.svg",
          sfd::app::render_svg(sfd::app::spectrum_figure(seen->observer, seen->spectrum, seen->peaks, o.fault_band, style)));
      std::printf(", %s.spectrum.svg", stem.c_str());
      summary["outputs"]["plots"].push_back(stem + ".spectrum.svg");
    }
    std::printf("\n");
    if (!residual_plots.empty()) {
      std::printf("residuals (seed %llu):", static_cast<unsigned long long>(residual_seed));
      for (std::size_t i = 0; i < residual_plots.size(); ++i) std::printf("%s %s", i ? "," : "", residual_plots[i].c_str());
      std::printf(" (and .csv)\n");
      summary["outputs"]["residual_plots"] = residual_plots;
      summary["outputs"]["residual_seed"] = residual_seed;
    }
    summary["interrupted"] = shown.status == sfd::design::DesignStatus::ForcedStop;
    if (!a.summary_json.empty()) outputs.write(a.summary_json, summary.dump(2) + "\n");
    outputs.commit();  // the gains, header, plots and summary together
    // Stopped by a signal: the shell's status for it (130 for SIGINT, 143 for SIGTERM).
    return shown.status == sfd::design::DesignStatus::ForcedStop ? signal_status(stopped_by ? stopped_by.load() : SIGINT)
                                                                  : status(ExitCode::Done);
  } catch (const sfd::Error& e) {
    progress.reset();
    std::fputs(sfd::app::error_line("sfd-design", e.what()).c_str(), stderr);
    return stopped_by ? signal_status(stopped_by.load()) : status(ExitCode::BadInput);  // a signal during identification or evaluation
  } catch (const std::exception& e) {
    progress.reset();
    std::fputs(sfd::app::error_line("sfd-design", e.what()).c_str(), stderr);
    return status(ExitCode::Unexpected);
  }
}
