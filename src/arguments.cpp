#include "sfd_app/arguments.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>

#include <CLI/CLI.hpp>

#include "sfd/band.hpp"
#include "sfd/error.hpp"

namespace sfd::app {

namespace {

/// The options of LogArguments, one wording for every tool that reads logs.
/// Ground truth (--fault-columns) only where a log may have it: not for
/// calibration (fault-free logs) nor a live monitor.
void add_log_options(CLI::App& app, LogArguments& a, bool ground_truth) {
  auto* tolerance = app.add_option("--time-tolerance", a.time_tolerance,
                                   "with --time-column: a step may differ from sample_time by this fraction of it")
                        ->capture_default_str()
                        ->check(CLI::Range(1e-12, 0.999999));
  app.add_option("--u-columns", a.u_columns,
                 "input column(s) of the recorded CSV (default: the configuration's input names, as sfd-simulate writes them)");
  app.add_option("--y-columns", a.y_columns,
                 "output column(s) of the recorded CSV (default: y, or y1 y2 ... for several outputs, as sfd-simulate writes them)");
  if (ground_truth)
    app.add_option("--fault-columns", a.fault_columns, "ground-truth fault column(s): non-zero = faulty");
  tolerance->needs(app.add_option("--time-column", a.time_column, "time column, checked to advance by sample_time"));
  app.add_option("--decimal", a.decimal,
                 "the CSV's decimal mark: point, comma (\"0,25\", with ';' or tab between cells) or auto (comma only "
                 "where the cells read no other way)")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "point", "comma"}));
}

/// NAME=GAINS.json pairs; throws sfd::Error for another form or a duplicate name.
std::vector<std::pair<std::string, std::string>> observer_pairs(const std::vector<std::string>& specs) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& spec : specs) {
    const auto eq = spec.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size())
      throw sfd::Error("--observer", "expected NAME=GAINS.json, got '" + spec + "'");
    out.emplace_back(spec.substr(0, eq), spec.substr(eq + 1));
  }
  return out;
}

/// Throws sfd::Error naming `option` if a value repeats.
template <typename T>
void check_distinct(const std::vector<T>& values, const char* option) {
  for (std::size_t i = 0; i < values.size(); ++i)
    for (std::size_t j = i + 1; j < values.size(); ++j)
      if (values[i] == values[j]) {
        std::ostringstream v;
        v << values[i];
        throw sfd::Error(option, "'" + v.str() + "' is given twice");
      }
}

/// A noise or start seed: a whole number in [0, 2^64 - 1], refused (not clamped) beyond.
const CLI::Validator seed_value(
    [](const std::string& text) -> std::string {
      std::uint64_t v = 0;
      const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
      if (text.empty() || ec != std::errc() || end != text.data() + text.size())
        return "a seed is a whole number in [0, 18446744073709551615], got '" + text + "'";
      return "";
    },
    "SEED");

/// A number that is finite (CLI11's ranges let NaN through: no comparison fails for it).
const CLI::Validator finite_value(
    [](const std::string& text) -> std::string {
      try {
        return std::isfinite(std::stod(text)) ? "" : "must be a finite number, got '" + text + "'";
      } catch (const std::exception&) {
        return "";  // not a number at all: the conversion's own message follows
      }
    },
    "");

void check_log_arguments(const LogArguments& a) {
  check_distinct(a.u_columns, "--u-columns");
  check_distinct(a.y_columns, "--y-columns");
  check_distinct(a.fault_columns, "--fault-columns");
}

}  // namespace

LogColumns log_columns(const LogArguments& a) {
  LogColumns c;
  c.u_columns = a.u_columns;
  c.y_columns = a.y_columns;
  c.fault_columns = a.fault_columns;
  c.time_column = a.time_column;
  c.time_tolerance = a.time_tolerance;
  c.decimal = decimal_mark(a.decimal, "--decimal");
  return c;
}

std::string error_line(const char* tool, const std::string& what, const char* suffix) {
  std::string line = std::string(tool) + ": error: ";
  for (char ch : what) {
    if (ch == '\n') line += "\\n";
    else if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f) line += '?';
    else line += ch;
  }
  return line + suffix + "\n";
}

namespace {

/// Parses, then runs `check` (the value checks that need no file).
template <typename Check>
ParseOutcome parse_with(CLI::App& app, const char* tool, int argc, const char* const* argv, Check check) {
  if (argc < 1 || argv == nullptr) return {status(ExitCode::BadCommandLine), error_line(tool, "no program name in the argument vector")};
  app.set_version_flag("--version", std::string(tool) + " " SFD_VERSION, "print the version and exit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForVersion&) {
    return {status(ExitCode::Done), std::string(tool) + " " SFD_VERSION "\n"};
  } catch (const CLI::CallForAllHelp&) {
    return {status(ExitCode::Done), app.help("", CLI::AppFormatMode::All)};
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return {status(ExitCode::Done), app.help()};  // --help
    return {status(ExitCode::BadCommandLine), error_line(tool, e.what(), " (see --help)")};
  }
  try {
    check();
  } catch (const sfd::Error& e) {
    return {status(ExitCode::BadInput), error_line(tool, e.what())};
  }
  return {};
}

}  // namespace

ParseOutcome parse_simulate_arguments(int argc, const char* const* argv, SimulateArguments& a) {
  CLI::App app{"Simulate a sandwich system with backlash, run fault-detection observers on it,\n"
               "write residuals to CSV and print missed/false-alarm rates.",
               "sfd-simulate"};
  std::vector<std::string> observer_specs;
  auto* config = app.add_option("config", a.config, "system + scenario description (JSON)");
  app.add_option("-s,--scenario", a.scenarios, "scenario(s) to run (default: all in the file)");
  app.add_option("--seed", a.seed, "noise seed (overrides noise_seed in the file)")->check(seed_value);
  app.add_option("-o,--out-dir", a.out_dir, "folder for the residual CSVs, one per scenario")->capture_default_str();
  app.add_option("--off", a.disabled, "switch off the disturbance(s) with this name");
  app.add_option("--observer", observer_specs, "add an observer from a gains file: NAME=GAINS.json");
  app.add_option("--consecutive", a.consecutive, "alarms in a row that confirm a detection")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  app.add_option("--recorded", a.recorded, "run the observers on measured data (CSV; - for stdin) instead of simulating");
  app.add_option("--recorded-out", a.recorded_out,
                 "residual CSV written in --recorded mode (- for stdout; default OUT_DIR/recorded.csv)");
  add_log_options(app, a, true);
  auto* threshold = app.add_option("--threshold", a.threshold,
                                   "alarm threshold in --recorded mode (default: the first scenario's)");
  app.add_option("--thresholds", a.thresholds_file,
                 "in --recorded mode, each observer's threshold from this file of sfd-calibrate")
      ->excludes(threshold);
  app.add_option("--monte-carlo", a.monte_carlo_runs, "run N noise seeds (seed, seed + 1, ...) and print statistics")
      ->check(CLI::Range(std::size_t(0), std::size_t(1000000)));
  app.add_option("--threads", a.threads, "threads for --monte-carlo (default: all cores)")
      ->check(CLI::Range(0u, 4096u));
  app.add_flag("--random-phases", a.random_phases, "with --monte-carlo: draw each sine disturbance's phase per run");
  app.add_option("--random-onsets", a.random_onsets,
                 "with --monte-carlo: run the N seeds in K onset sets, each with every scenario's whole fault pattern "
                 "at an onset drawn from its range and drawn disturbance phases (seeds 3001, ...), and print the "
                 "statistics over the sets")
      ->check(CLI::Range(1, 1000))
      ->excludes(app.get_option("--random-phases"));
  app.add_option("--recovery", a.recovery,
                 "leave the R fault-free samples after each fault out of the false-alarm rate (overrides the file's "
                 "recovery; default 0: every one counts)")
      ->check(CLI::Range(0, 100000000));
  app.add_option("--rms-window", a.rms_window, "evaluate the moving RMS of the residual over W samples")
      ->check(CLI::Range(1, 100000000));
  app.add_flag("--write-disturbances", a.with_disturbances, "append the disturbance signals to the CSV");
  app.add_option("--summary-json", a.summary_json,
                 "also write the printed figures as JSON (- for stdout; the report then goes to stderr); with "
                 "--monte-carlo, every run's record too, so that summaries of disjoint seed ranges merge (--merge)");
  auto* merge = app.add_option("--merge", a.merge,
                               "print (and with --summary-json write) the statistics of the runs in these Monte Carlo "
                               "summaries, merged: exactly those of one run over all their seeds");
  // An option the chosen mode would not use is an error, not silently ignored.
  for (const char* recorded_only : {"--recorded-out", "--time-tolerance", "--u-columns", "--y-columns",
                                    "--fault-columns", "--time-column", "--threshold", "--thresholds", "--decimal"})
    app.get_option(recorded_only)->needs(app.get_option("--recorded"));
  for (const char* monte_carlo_only : {"--threads", "--random-phases", "--random-onsets"})
    app.get_option(monte_carlo_only)->needs(app.get_option("--monte-carlo"));
  app.get_option("--monte-carlo")->excludes(app.get_option("--recorded"));
  app.get_option("--write-disturbances")->excludes(app.get_option("--recorded"));
  for (const char* file_option : {"--out-dir", "--write-disturbances"})  // Monte Carlo writes no files
    app.get_option("--monte-carlo")->excludes(app.get_option(file_option));
  auto* check = app.add_flag("--check", a.check,
                             "load CONFIG (and --observer files, --scenario and --off names), report the first "
                             "problem or 'ok', run nothing");
  for (const char* run_option : {"--seed", "--out-dir", "--consecutive", "--recovery", "--recorded", "--recorded-out",
                                 "--time-tolerance", "--u-columns",
                                 "--y-columns", "--fault-columns", "--time-column", "--threshold", "--thresholds",
                                 "--decimal", "--monte-carlo",
                                 "--threads", "--random-phases", "--random-onsets", "--rms-window",
                                 "--write-disturbances"})
    check->excludes(app.get_option(run_option));
  app.callback([&] {
    if (a.merge.empty() && config->count() == 0) throw CLI::RequiredError("config");
  });
  for (auto* option : app.get_options())  // a merge reads summaries only
    if (option != merge && option->get_name() != "--summary-json" && option->get_name() != "--help")
      merge->excludes(option);
  return parse_with(app, "sfd-simulate", argc, argv, [&] {
    if (a.summary_json == "-" && a.recorded_out == "-")
      throw sfd::Error("--summary-json", "and --recorded-out cannot both be standard output");
    a.observers = observer_pairs(observer_specs);
    check_log_arguments(a);
  });
}

ParseOutcome parse_calibrate_arguments(int argc, const char* const* argv, CalibrateArguments& a) {
  CLI::App app{"Calibrate alarm thresholds on fault-free logs of the machine: run every observer on the logs, set\n"
               "each r_t so that the false-alarm rate is below a target with a stated confidence (the samples'\n"
               "correlation counted), check it on a held-back part of the logs, and write a thresholds file\n"
               "that sfd-simulate --recorded and sfd-monitor read (--thresholds).",
               "sfd-calibrate"};
  std::vector<std::string> observer_specs;
  app.add_option("config", a.config, "system description (JSON): the plant and its observers")->required();
  app.add_option("logs", a.logs, "fault-free log(s), CSV as --recorded reads them")->required();
  app.add_option("--observer", observer_specs, "add an observer from a gains file: NAME=GAINS.json");
  auto* rate = app.add_option("--false-rate", a.false_rate,
                              "target false-alarm rate in (0, 1) (default: the configuration's first scenario rule)");
  auto* factor = app.add_option("--max-factor", a.max_factor, "r_t = F x the largest evaluated residual instead");
  rate->excludes(factor);
  app.add_option("--confidence", a.confidence, "confidence that the true false rate is below the target")
      ->capture_default_str()
      ->check(CLI::Range(1e-6, 0.999999));
  app.add_option("--hold-out", a.hold_out,
                 "fraction of each log (its end) held back to check the thresholds on; 0: no check")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.95));
  app.add_option("--rms-window", a.rms_window, "calibrate the moving RMS of the residual over W samples")
      ->check(CLI::Range(1, 100000000));
  app.add_option("-o,--output", a.output, "the thresholds file to write")->capture_default_str();
  app.add_option("--summary-json", a.summary_json, "also write the printed figures as JSON (- for stdout)");
  add_log_options(app, a, false);
  return parse_with(app, "sfd-calibrate", argc, argv, [&] {
    a.observers = observer_pairs(observer_specs);
    check_log_arguments(a);
    if (a.false_rate && !(*a.false_rate > 0 && *a.false_rate < 1))
      throw sfd::Error("--false-rate", "must lie in (0, 1), got " + std::to_string(*a.false_rate));
    if (a.max_factor && !(*a.max_factor > 0))
      throw sfd::Error("--max-factor", "must be > 0, got " + std::to_string(*a.max_factor));
    if (a.output == "-" && a.summary_json == "-")
      throw sfd::Error("--summary-json", "and --output cannot both be standard output");
    std::vector<std::string> names;
    for (const auto& [name, file] : a.observers) names.push_back(name);
    check_distinct(names, "--observer");
  });
}

ParseOutcome parse_monitor_arguments(int argc, const char* const* argv, MonitorArguments& a) {
  CLI::App app{"Watch a live log: run every observer on CSV rows as they arrive (standard input, or a file it\n"
               "follows), and write one JSON line per alarm event (started, confirmed, cleared) on standard output,\n"
               "line by line. Memory does not grow with the run; SIGTERM or SIGINT ends it after the row in hand.",
               "sfd-monitor"};
  std::vector<std::string> observer_specs;
  app.add_option("config", a.config, "system description (JSON): the plant and its observers")->required();
  app.add_option("input", a.input, "the log: a CSV file, or - for standard input")->capture_default_str();
  app.add_option("--observer", observer_specs, "add an observer from a gains file: NAME=GAINS.json");
  auto* file = app.add_option("--thresholds", a.thresholds_file, "each observer's threshold from a file of sfd-calibrate");
  auto* fixed = app.add_option("--threshold", a.threshold, "one alarm threshold for every observer");
  file->excludes(fixed);
  auto* scenario = app.add_option("-s,--scenario", a.scenario,
                                  "without --thresholds or --threshold: the thresholds this scenario's rule sets on "
                                  "simulated fault-free runs (default: the first scenario)");
  auto* seed = app.add_option("--seed", a.seed, "with the scenario rule: the noise seed of its runs")
                   ->check(seed_value);
  for (auto* o : {scenario, seed}) o->excludes(file)->excludes(fixed);
  app.add_option("--rms-window", a.rms_window, "evaluate the moving RMS of the residual over W samples")
      ->check(CLI::Range(1, 100000000));
  app.add_flag("--follow", a.follow, "at the end of a regular file, wait for more rows until SIGTERM; a rotated file (truncated, or replaced under its name) is read again from its start, as tail -F");
  app.add_option("--bad-rows", a.bad_rows,
                 "a row that does not read: stop (exit 1) or skip it (counted, reported on stderr; the observers keep "
                 "their state)")
      ->capture_default_str()
      ->check(CLI::IsMember({"stop", "skip"}));
  app.add_option("--events", a.events, "write every event, or only confirmed ones and their clearing")
      ->capture_default_str()
      ->check(CLI::IsMember({"all", "confirmed"}));
  app.add_option("--consecutive", a.consecutive, "alarms in a row that confirm an alarm event")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  app.add_option("--clear-after", a.clear_after, "quiet samples in a row that clear it (default: --consecutive)")
      ->check(CLI::Range(1, 100000000));
  add_log_options(app, a, false);
  return parse_with(app, "sfd-monitor", argc, argv, [&] {
    a.observers = observer_pairs(observer_specs);
    check_log_arguments(a);
    if (a.threshold && !(*a.threshold >= 0))
      throw sfd::Error("--threshold", "must be finite and >= 0, got " + std::to_string(*a.threshold));
    std::vector<std::string> names;
    for (const auto& [name, file] : a.observers) names.push_back(name);
    check_distinct(names, "--observer");
  });
}

void check_disjoint_seeds(const std::vector<std::uint64_t>& train, const std::vector<std::uint64_t>& eval) {
  for (auto seed : eval)
    if (std::find(train.begin(), train.end(), seed) != train.end())
      throw sfd::Error("--eval-seeds", "seed " + std::to_string(seed) +
                                           " is also a training seed: training and evaluation never share seeds");
}

void check_detection_limits(int starts, int free_zero_pairs, int train_phases, std::optional<int> train_onsets,
                            double missed_weight, double false_weight) {
  auto within = [](const char* field, double v, double lo, double hi) {
    if (!(v >= lo && v <= hi)) detail::raise(field, "must lie in [", lo, ", ", hi, "], got ", v);
  };
  within("starts", starts, 1, DesignLimits::starts);
  within("free_zero_pairs", free_zero_pairs, 0, DesignLimits::free_zero_pairs);
  within("train_phases", train_phases, 1, DesignLimits::train_phases);
  if (train_onsets) within("train_onsets", *train_onsets, 0, DesignLimits::train_onsets);
  within("missed_weight", missed_weight, 0, DesignLimits::weight);
  within("false_weight", false_weight, 0, DesignLimits::weight);
}

ParseOutcome parse_design_arguments(int argc, const char* const* argv, DesignArguments& a) {
  CLI::App app{"Design the gains of a robust fault-detection observer (Zhou & Tan 2015) for the system in CONFIG.",
               "sfd-design"};
  a.eval_seeds.clear();
  for (std::uint64_t s = 1; s <= 20; ++s) a.eval_seeds.push_back(s);
  app.add_option("config", a.config, "system description (JSON)")->required();
  app.add_option("-o,--output", a.output, "gains file to write (the format sfd-simulate reads)")->capture_default_str();
  app.add_option("--method", a.method,
                 "pole (default for one output), gain (the paper's COBYLA over K2, K3, K4) or gain-gradient "
                 "(nonsmooth BFGS over K2, K3, K4 with exact gradients; any number of outputs)")
      ->check(CLI::IsMember({"pole", "gain", "gain-gradient"}));
  app.add_option("--starts", a.starts, "number of seeded starts")->check(CLI::Range(1, DesignLimits::starts));
  app.add_option("--rho-max", a.rho_max, "stability margin: rho(A~) <= rho_max, in (0, 1)");
  app.add_option("--fault-band", a.fault_band, "fault band LOW HIGH [rad/s]")->expected(2);
  app.add_option("--disturbance-band", a.disturbance_band, "disturbance band LOW HIGH [rad/s]")->expected(2);
  app.add_option("--frequencies", a.frequencies, "frequencies to assign [rad/s] (skip identification)");
  app.add_option("--notches", a.notches,
                 "several outputs: every-output (each frequency nulled in every output, one block of K1 per output; "
                 "the default for --objective j) or one-combination (one block per frequency, nulled in one "
                 "combination of the outputs; the default for --objective detection, whose search moves its notches)")
      ->check(CLI::IsMember({"every-output", "one-combination"}));
  app.add_option("--peaks", a.peaks, "number of frequencies to identify")->check(CLI::Range(1, DesignLimits::peaks));
  app.add_option("--max-evaluations", a.max_evaluations, "evaluation budget per start");
  app.add_option("--max-time", a.max_time,
                 "time budget [s]: the searches stop after this long and keep their best, which is evaluated and "
                 "written; the exit status is then 5")
      ->check(finite_value & CLI::Range(0.001, 1e7));
  app.add_option("--header", a.header, "also write the design as a C++ header of float arrays for firmware (as sfd-embed)");
  app.add_option("--objective", a.objective,
                 "j: minimise J = H-inf,F / H-,F (docs/method.md §4.3); detection: fewest missed + false alarms at the scenarios' "
                 "thresholds, trained on simulated runs")
      ->check(CLI::IsMember({"j", "detection"}))
      ->capture_default_str();
  std::vector<CLI::Option*> detection_only;  // refused with --objective j, which would ignore them
  detection_only.push_back(app.add_option("--train-noise", a.train_noise,
                     "detection: expected (the rates' expectation over output noise, no seed; the default) or seeds "
                     "(one training run per seed, the default when --train-seeds is given or noise drives the plant)")
      ->check(CLI::IsMember({"expected", "seeds"})));
  auto* train_seeds =
      app.add_option("--train-seeds", a.train_seeds, "detection: noise seeds of the training runs")
          ->capture_default_str()
          ->check(seed_value);
  detection_only.push_back(train_seeds);
  detection_only.push_back(app.add_option("--eval-seeds", a.eval_seeds, "detection: noise seeds of the evaluation runs (disjoint from training)")
      ->check(seed_value));
  detection_only.push_back(app.add_option("--detection-search", a.detection_search,
                 "detection: gradient (L-BFGS on the exact gradient, then a short COBYLA polish; COBYLA where a "
                 "counted target false rate has no gradient) or cobyla (annealed COBYLA stages, slower)")
      ->capture_default_str()
      ->check(CLI::IsMember({"gradient", "cobyla"})));
  detection_only.push_back(app.add_option("--free-zero-pairs", a.free_zero_pairs, "detection: extra free zero pairs to try, one at a time")
      ->capture_default_str()
      ->check(CLI::Range(0, DesignLimits::free_zero_pairs)));
  detection_only.push_back(app.add_option("--train-phases", a.train_phases,
                 "detection: train on each scenario with this many disturbance-phase sets: the file's, then phases "
                 "drawn from seeds 1001, 1002, ... (never the evaluation seeds)")
      ->capture_default_str()
      ->check(CLI::Range(1, DesignLimits::train_phases)));
  detection_only.push_back(app.add_option("--train-onsets", a.train_onsets,
                 "detection: also train on each scenario with its whole fault pattern moved to this many onsets "
                 "spread over its range (the scenario's \"onsets\", default after the transient), each under drawn "
                 "disturbance phases (seeds 2001, 2002, ...), with seeded training each at one of the training seeds "
                 "in turn; 0: the file's onsets only. Default: 4 (docs/method.md 6.2)")
      ->check(CLI::Range(0, DesignLimits::train_onsets)));
  detection_only.push_back(app.add_option("--onset-sets", a.onset_sets,
                 "detection: evaluate on this many random onset sets (every scenario's faults at a drawn onset, "
                 "drawn phases) x the evaluation seeds; 0: no random-onset table")
      ->capture_default_str()
      ->check(CLI::Range(0, DesignLimits::onset_sets)));
  detection_only.push_back(app.add_option("--shift", a.shift, "detection: fault onsets moved by this many samples in the unseen scenario")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000000)));
  detection_only.push_back(app.add_option("--missed-weight", a.missed_weight,
                                          "detection: weight of the missed-alarm rate in the objective")
                               ->capture_default_str()
                               ->check(finite_value & CLI::Range(0.0, DesignLimits::weight)));
  detection_only.push_back(app.add_option("--false-weight", a.false_weight,
                                          "detection: weight of the false-alarm rate in the objective (fewer false "
                                          "alarms at the cost of missed ones when above --missed-weight)")
                               ->capture_default_str()
                               ->check(finite_value & CLI::Range(0.0, DesignLimits::weight)));
  app.add_option("--frequency-axis", a.frequency_axis, "plots: log or linear frequency axis")
      ->check(CLI::IsMember({"log", "linear"}))
      ->capture_default_str();
  app.add_option("--magnitude", a.magnitude, "plots: magnitudes as abs (on a log axis) or db")
      ->check(CLI::IsMember({"abs", "db"}))
      ->capture_default_str();
  app.add_flag("-q,--quiet", a.quiet, "no progress on stderr");
  app.add_option("--summary-json", a.summary_json,
                 "also write the printed figures as JSON (- for stdout; the report then goes to stderr)");
  app.add_option("--seed", a.seed, "seed of the starts")->check(seed_value);
  return parse_with(app, "sfd-design", argc, argv, [&] {
    if (a.summary_json == "-" && a.output == "-")
      throw sfd::Error("--summary-json", "and --output cannot both be standard output");
    if (a.objective != "detection")
      for (const auto* option : detection_only)
        if (option->count()) throw sfd::Error(option->get_name(), "applies to --objective detection only");
    if (a.train_noise.empty()) a.train_noise = train_seeds->count() ? "seeds" : "expected";
    if (a.train_noise == "expected" && train_seeds->count())
      throw sfd::Error("--train-seeds", "needs --train-noise seeds (expected training uses no seed)");
    // Expected training uses no seed; sfd-design checks again if it has to fall back to seeds.
    if (a.train_noise == "seeds") check_disjoint_seeds(a.train_seeds, a.eval_seeds);
    check_distinct(a.train_seeds, "--train-seeds");
    check_distinct(a.eval_seeds, "--eval-seeds");
    check_distinct(a.frequencies, "--frequencies");
  });
}

ParseOutcome parse_embed_arguments(int argc, const char* const* argv, EmbedArguments& a) {
  CLI::App app{"Write an observer of CONFIG as a C++ header of constexpr arrays (model Al, B, C; gains K1..K4)\n"
               "for firmware that runs sfd::Observer without exceptions or a heap.",
               "sfd-embed"};
  app.add_option("config", a.config, "system description (JSON)")->required();
  auto* by_name = app.add_option("--observer", a.observer, "observer of CONFIG to export (default: the first)");
  app.add_option("--gains", a.gains, "export the gains in this file (sfd-design's output) instead")->excludes(by_name);
  app.add_option("-o,--output", a.output, "header to write")->capture_default_str();
  app.add_option("--namespace", a.name_space, "C++ namespace of the arrays")->capture_default_str();
  app.add_flag("--double", a.use_double, "double-precision arrays (default: float)");
  app.add_option("--summary-json", a.summary_json, "also write what was exported as JSON (- for stdout)");
  return parse_with(app, "sfd-embed", argc, argv, [&] {
    if (a.summary_json == "-" && a.output == "-")
      throw sfd::Error("--summary-json", "and --output cannot both be standard output");
  });
}

ParseOutcome parse_discretize_arguments(int argc, const char* const* argv, DiscretizeArguments& a) {
  CLI::App app{"Sample a continuous-time block x' = A x + B u with a zero-order hold: prints the discrete\n"
               "A, B (x(k+1) = A x(k) + B u(k)) as JSON, ready for a configuration's plant section.",
               "sfd-discretize"};
  app.add_option("system", a.input, "continuous-time block: JSON {\"A\": [[...]], \"B\": [[...]]}")->required();
  app.add_option("-T,--sample-time", a.sample_time, "sample time T [s]")->required();
  app.add_option("-o,--output", a.output, "file to write (default: standard output)");
  app.add_option("--summary-json", a.summary_json,
                 "also write the block's sizes, T and the discrete A, B as JSON (- for stdout: then give -o)");
  return parse_with(app, "sfd-discretize", argc, argv, [&] {
    check_sample_time(a.sample_time);
    if (a.summary_json == "-" && (a.output.empty() || a.output == "-"))
      throw sfd::Error("--summary-json", "and the output cannot both be standard output (give -o FILE)");
  });
}

ParseOutcome parse_analyze_arguments(int argc, const char* const* argv, AnalyzeArguments& a) {
  CLI::App app{"Certified indices (H-inf,F, H-,F, J, J*), stability and the error dynamics of an observer of CONFIG\n"
               "or of a gains file, as text and JSON.",
               "sfd-analyze"};
  app.add_option("config", a.config, "system description (JSON)")->required();
  auto* by_name = app.add_option("--observer", a.observer, "observer of CONFIG to analyse (default: the first)");
  app.add_option("--gains", a.gains, "analyse the gains in this file (sfd-design's output) instead")->excludes(by_name);
  app.add_option("--fault-band", a.fault_band, "fault band LOW HIGH [rad/s] (default: the gains file's, else CONFIG's)")
      ->expected(2);
  app.add_option("--disturbance-band", a.disturbance_band, "disturbance band LOW HIGH [rad/s] (default as --fault-band)")
      ->expected(2);
  app.add_option("--summary-json", a.summary_json,
                 "also write the figures and the error dynamics as JSON (- for stdout; the report then goes to stderr)");
  return parse_with(app, "sfd-analyze", argc, argv, [] {});
}

}  // namespace sfd::app
