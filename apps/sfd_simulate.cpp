// sfd-simulate: simulate a sandwich plant with backlash under fault scenarios,
// run the configured observers, write residual CSVs and print alarm rates.

#include <cstdio>
#include <exception>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "sfd/error.hpp"
#include "sfd_app/config.hpp"
#include "sfd_app/csv.hpp"
#include "sfd_app/recorded.hpp"
#include "sfd_app/simulation.hpp"

namespace {

void print_run(const sfd::app::Config& c, const sfd::app::SimulationRun& run, const std::string& csv,
               const std::string& svg, std::size_t consecutive) {
  const auto& r0 = run.observers.front().rates;
  std::printf("scenario %s: seed %llu, samples %d..%d evaluated (%zu faulty, %zu fault-free)\n", run.scenario.c_str(),
              static_cast<unsigned long long>(run.seed), c.transient, c.samples - 1, r0.faulty, r0.fault_free);
  std::printf("  %-16s %10s %9s %9s %9s", "observer", "threshold", "missed", "false", "rho(A~)");
  const auto& events = run.observers.front().events;
  for (const auto& e : events) {
    const std::string head = c.fault_names[e.channel] + "@" + std::to_string(e.onset);
    std::printf("  %14s", head.c_str());
  }
  std::printf("\n");
  for (const auto& o : run.observers) {
    std::printf("  %-16s %10.4g %8.2f%% %8.2f%% %9.6f", o.name.c_str(), o.threshold, 100 * o.rates.missed_rate(),
                100 * o.rates.false_rate(), o.spectral_radius);
    for (const auto& e : o.events) {
      std::string d = e.detected ? std::to_string(e.delay()) : "-";
      d += " / ";
      d += e.confirmed ? std::to_string(e.confirmed_delay()) : "-";
      std::printf("  %14s", d.c_str());
    }
    std::printf("\n");
  }
  for (const auto& ref : c.scenario(run.scenario).references)
    std::printf("  %-16s %10s %8.2f%% %8.2f%%   (reference)\n", ref.label.c_str(), "", ref.missed, ref.false_alarms);
  if (!events.empty())
    std::printf("  delays: samples from onset to the first alarm / to the first of %zu alarms in a row (T = %g s)\n",
                consecutive, c.sample_time);
  if (c.fault_names.size() > 1) {
    std::printf("  missed per fault:");
    for (const auto& o : run.observers) {
      std::printf(" %s", o.name.c_str());
      for (std::size_t j = 0; j < c.fault_names.size(); ++j)
        std::printf("%s%s %.1f%%", j ? ", " : " (", c.fault_names[j].c_str(), 100 * o.channel_missed[j]);
      std::printf(");");
    }
    std::printf("\n");
  }
  std::printf("  residuals: %s, plot: %s\n", csv.c_str(), svg.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Simulate a sandwich system with backlash, run fault-detection observers on it,\n"
               "write residuals to CSV and print missed/false-alarm rates.",
               "sfd-simulate"};
  std::string config_path;
  std::vector<std::string> scenarios, disabled, extra_observers;
  std::optional<std::uint64_t> seed;
  std::string out_dir = "sfd-out";
  bool with_disturbances = false;
  std::size_t consecutive = 5;
  std::string recorded, recorded_out = "residuals.csv", time_column;
  std::vector<std::string> u_columns{"u"}, y_columns{"y"}, fault_columns;
  std::optional<double> threshold;
  app.add_option("config", config_path, "system + scenario description (JSON)")->required();
  app.add_option("-s,--scenario", scenarios, "scenario(s) to run (default: all in the file)");
  app.add_option("--seed", seed, "noise seed (overrides noise_seed in the file)");
  app.add_option("-o,--out-dir", out_dir, "folder for the residual CSVs, one per scenario")->capture_default_str();
  app.add_option("--off", disabled, "switch off the disturbance(s) with this name");
  app.add_option("--observer", extra_observers, "add an observer from a gains file: NAME=GAINS.json");
  app.add_option("--consecutive", consecutive, "alarms in a row that confirm a detection")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  app.add_option("--recorded", recorded, "run the observers on measured data (CSV) instead of simulating");
  app.add_option("--recorded-out", recorded_out, "residual CSV written in --recorded mode")->capture_default_str();
  app.add_option("--u-columns", u_columns, "input column(s) of the recorded CSV")->capture_default_str();
  app.add_option("--y-columns", y_columns, "output column(s) of the recorded CSV")->capture_default_str();
  app.add_option("--fault-columns", fault_columns, "ground-truth fault column(s): non-zero = faulty");
  app.add_option("--time-column", time_column, "time column, checked to advance by sample_time");
  app.add_option("--threshold", threshold, "alarm threshold in --recorded mode (default: the first scenario's)");
  app.add_flag("--write-disturbances", with_disturbances, "append the disturbance signals to the CSV");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "sfd-simulate: error: %s (see --help)\n", e.what());
    return 2;
  }

  try {
    sfd::app::Config config = sfd::app::load_config(config_path);
    for (const auto& name : disabled) config.disable_disturbance(name);
    for (const auto& spec : extra_observers) {
      const auto eq = spec.find('=');
      if (eq == std::string::npos) throw sfd::Error("--observer", "expected NAME=GAINS.json, got '" + spec + "'");
      sfd::app::add_observer_from_file(config, spec.substr(0, eq), spec.substr(eq + 1));
    }
    if (!recorded.empty()) {
      sfd::app::RecordedOptions ro{u_columns, y_columns, fault_columns, time_column,
                                   threshold.value_or(config.scenarios.front().threshold), std::size_t(config.transient)};
      const auto sum = sfd::app::run_recorded(config, recorded, recorded_out, ro);
      std::printf("recorded %s: %zu samples, residuals: %s\n", recorded.c_str(), sum.rows, recorded_out.c_str());
      if (!fault_columns.empty()) {
        std::printf("  %-16s %10s %9s %9s\n", "observer", "threshold", "missed", "false");
        for (std::size_t i = 0; i < sum.observers.size(); ++i)
          std::printf("  %-16s %10.4g %8.2f%% %8.2f%%\n", sum.observers[i].c_str(), ro.threshold,
                      100 * sum.rates[i].missed_rate(), 100 * sum.rates[i].false_rate());
      }
      return 0;
    }
    if (scenarios.empty())
      for (const auto& s : config.scenarios) scenarios.push_back(s.name);
    const std::uint64_t used_seed = seed.value_or(config.noise_seed);
    for (const auto& name : scenarios) {
      const auto& sc = config.scenario(name);
      const auto run = sfd::app::simulate(config, sc, used_seed, consecutive);
      const auto csv = std::filesystem::path(out_dir) / (name + ".csv");
      const auto svg = std::filesystem::path(out_dir) / (name + ".svg");
      sfd::app::write_run_csv(csv, config, run, with_disturbances);
      sfd::app::write_file_atomically(svg, sfd::app::run_svg(config, run));
      print_run(config, run, csv.string(), svg.string(), consecutive);
    }
  } catch (const sfd::Error& e) {
    std::fprintf(stderr, "sfd-simulate: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sfd-simulate: error: %s\n", e.what());
    return 3;
  }
  return 0;
}
