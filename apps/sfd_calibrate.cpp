// sfd-calibrate: thresholds from fault-free logs of the machine itself, with
// the confidence that the false-alarm rate stays below its target, checked on
// a held-back part of the logs, written to a thresholds file.

#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "sfd/error.hpp"
#include "sfd_app/arguments.hpp"
#include "sfd_app/calibration.hpp"
#include "sfd_app/config.hpp"
#include "sfd_app/output_file.hpp"
#include "sfd_app/summary.hpp"

using sfd::app::ExitCode;
using sfd::app::status;

namespace {

/// The rule asked for, or the configuration's first scenario rule that calibrates.
sfd::ThresholdRule chosen_rule(const sfd::app::CalibrateArguments& a, const sfd::app::Config& c, std::string& from) {
  using Kind = sfd::ThresholdRule::Kind;
  if (a.false_rate) return from = "--false-rate", sfd::ThresholdRule{Kind::FalseRate, *a.false_rate};
  if (a.max_factor) return from = "--max-factor", sfd::ThresholdRule{Kind::PeakFactor, *a.max_factor};
  for (const auto& s : c.scenarios)
    if (s.rule.kind != Kind::Fixed) {
      from = "scenario " + s.name + "'s rule";
      if (s.rule.kind == Kind::FalseRate && !(s.rule.value > 0))
        throw sfd::Error("--false-rate", "scenario " + s.name + "'s false rate is 0: give a target above 0");
      return s.rule;
    }
  throw sfd::Error("--false-rate", "the configuration's scenarios have fixed thresholds: give a target false rate "
                                   "(--false-rate) or a factor on the peak (--max-factor)");
}

std::string pct(double r) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g%%", 100 * r);
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  sfd::app::CalibrateArguments a;
  const auto parsed = sfd::app::parse_calibrate_arguments(argc, argv, a);
  if (!parsed.run()) {
    std::fputs(parsed.message.c_str(), parsed.exit_code == 0 ? stdout : stderr);
    return parsed.exit_code;
  }
  sfd::app::install_cleanup_handlers();
  try {
    if (a.summary_json == "-" || a.output == "-") sfd::app::keep_stdout_for_data();
    std::vector<std::string> inputs{a.config};
    inputs.insert(inputs.end(), a.logs.begin(), a.logs.end());
    for (const auto& [name, file] : a.observers) inputs.push_back(file);
    for (const auto& input : inputs)
      for (const auto& output : {a.output, a.summary_json})
        if (!output.empty() && output != "-") sfd::app::check_not_input(output, input, "the output");
    std::vector<std::filesystem::path> written{a.output};
    if (!a.summary_json.empty()) written.push_back(a.summary_json);
    sfd::app::check_distinct_outputs(written);  // before the logs are read
    auto config = sfd::app::load_config(a.config);
    if (a.rms_window) config.rms_window = *a.rms_window;
    for (const auto& [name, file] : a.observers) sfd::app::add_observer_from_file(config, name, file);
    if (const auto note = sfd::app::mu_l_note(config); !note.empty()) std::fprintf(stderr, "sfd-calibrate: %s\n", note.c_str());

    sfd::app::CalibrationOptions o;
    std::string rule_from;
    o.rule = chosen_rule(a, config, rule_from);
    o.columns = sfd::app::log_columns(a);
    o.confidence = a.confidence;
    o.hold_out = a.hold_out;
    std::vector<std::filesystem::path> logs(a.logs.begin(), a.logs.end());
    const auto cal = sfd::app::calibrate_on_logs(config, logs, o);

    const bool by_rate = o.rule.kind == sfd::ThresholdRule::Kind::FalseRate;
    const std::string statistic = config.rms_window > 1 ? "the moving RMS of |r| over " +
                                                              std::to_string(config.rms_window) + " samples"
                                                        : "|r(k)|";
    std::printf("calibrated on %zu fault-free log(s), %s after the first %d samples of each:\n", cal.logs.size(),
                statistic.c_str(), config.transient);
    for (const auto& l : cal.logs)
      std::printf("  %s: %zu rows, %zu to calibrate, %zu held back\n", l.source.c_str(), l.rows, l.calibration,
                  l.held_back);
    if (by_rate)
      std::printf("rule (%s): false rate <= %s with confidence %s; the samples' correlation counted (tau: the "
                  "correlation time of the exceedances, in samples)\n",
                  rule_from.c_str(), pct(o.rule.value).c_str(), pct(o.confidence).c_str());
    else
      std::printf("rule (%s): r_t = %g x the largest value; its false rate bounded at confidence %s\n",
                  rule_from.c_str(), o.rule.value, pct(o.confidence).c_str());
    std::printf("  %-16s %11s %10s %8s %11s %11s   %s\n", "observer", "threshold", "rate", "tau", "independent",
                "rate bound", o.hold_out > 0 ? "held back: rate [interval]" : "held back: none (--hold-out 0)");
    std::vector<std::string> refused;
    for (const auto& oc : cal.observers) {
      std::string held = "-";
      if (oc.has_held_back) {
        held = pct(oc.held_back.rate()) + " [" + pct(oc.held_back_interval.low) + ", " +
               pct(oc.held_back_interval.high) + "]";
        if (by_rate) held += sfd::app::held_back_contradicts(oc, o) ? " ABOVE the target" : " consistent";
      }
      std::printf("  %-16s %11.6g %10s %8.1f %11.0f %11s   %s\n", oc.name.c_str(), oc.threshold,
                  pct(oc.calibration.rate()).c_str(), oc.calibration.correlation_time,
                  oc.calibration.effective_samples(), pct(oc.rate_bound).c_str(), held.c_str());
      if (sfd::app::held_back_contradicts(oc, o)) refused.push_back(oc.name);
    }
    for (const auto& oc : cal.observers)  // what the clusters mean for confirming an alarm
      if (oc.calibration.correlation_time >= 5)
        std::printf("note: '%s' exceeds r_t in clusters of about %.0f samples: an alarm event confirmed by fewer "
                    "alarms in a row (--consecutive, 5 by default) confirms false clusters too\n",
                    oc.name.c_str(), oc.calibration.correlation_time);
    if (!refused.empty()) {
      std::string names;
      for (const auto& n : refused) names += (names.empty() ? "'" : ", '") + n + "'";
      throw sfd::Error("held back", "observer(s) " + names + ": the held-back part of the logs shows a false rate "
                       "above the target with confidence " + pct(o.confidence) + ", so the threshold is not "
                       "confirmed and no file is written. The logs' parts differ (a drift, a fault, another "
                       "operating point): calibrate on logs like those to be watched, or --hold-out 0 to skip the check");
    }
    const auto file = sfd::app::thresholds_file(config, cal, o);
    sfd::app::OutputSet outputs;
    outputs.write(a.output, sfd::app::thresholds_json(file).dump(2) + "\n");
    if (!a.summary_json.empty()) {
      auto j = sfd::app::summary_head("sfd-calibrate");
      j["config"] = a.config;
      j["thresholds_file"] = a.output;
      j["calibration"] = sfd::app::thresholds_json(file);
      outputs.write(a.summary_json, j.dump(2) + "\n");
    }
    outputs.commit();
    std::printf("thresholds: %s (for sfd-simulate --recorded and sfd-monitor: --thresholds %s)\n", a.output.c_str(),
                a.output.c_str());
    return status(ExitCode::Done);
  } catch (const sfd::Error& e) {
    std::fputs(sfd::app::error_line("sfd-calibrate", e.what()).c_str(), stderr);
    return status(ExitCode::BadInput);
  } catch (const std::exception& e) {
    std::fputs(sfd::app::error_line("sfd-calibrate", e.what()).c_str(), stderr);
    return status(ExitCode::Unexpected);
  }
}
