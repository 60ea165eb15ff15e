#include "sfd_app/calibration.hpp"

#include <cmath>

#include "sfd/error.hpp"
#include "sfd_app/fingerprint.hpp"
#include "sfd_app/simulation.hpp"
#include "sfd_app/streaming_evaluation.hpp"

namespace sfd::app {

Calibration calibrate_on_logs(const Config& c, const std::vector<std::filesystem::path>& logs,
                              const CalibrationOptions& o) {
  using Kind = sfd::ThresholdRule::Kind;
  if (logs.empty()) detail::raise("logs", "give at least one fault-free log");
  if (o.rule.kind == Kind::Fixed) detail::raise("rule", "a fixed threshold needs no calibration");
  if (o.rule.kind == Kind::FalseRate && !(o.rule.value > 0 && o.rule.value < 1))
    detail::raise("--false-rate", "must lie in (0, 1), got ", o.rule.value);
  if (o.rule.kind == Kind::PeakFactor && !(o.rule.value > 0 && std::isfinite(o.rule.value)))
    detail::raise("--max-factor", "must be finite and > 0, got ", o.rule.value);
  if (!(o.confidence > 0 && o.confidence < 1)) detail::raise("--confidence", "must lie in (0, 1), got ", o.confidence);
  if (!(o.hold_out >= 0 && o.hold_out < 1)) detail::raise("--hold-out", "must lie in [0, 1), got ", o.hold_out);

  const std::size_t m = c.observers.size();
  std::vector<std::vector<double>> calibration(m), held_back(m);
  Calibration out;
  std::size_t kept = 0;
  for (const auto& path : logs) {
    StreamingEvaluationOptions eo;
    eo.thresholds.assign(m, 0.0);
    eo.transient = std::size_t(c.transient);
    eo.rms_window = c.rms_window;
    eo.sample_time = c.sample_time;
    eo.plot = false;
    StreamingEvaluation evaluation(c, eo);  // the observers start from zero on every log
    FdLines lines(path);
    LogReader log(c, lines, lines.source(), o.columns);
    std::vector<std::vector<double>> values(m);
    while (log.next()) {
      if (const auto bad = evaluation.add(log.t(), log.u(), log.y(), log.active()))
        detail::raise(log.where(), "observer '", c.observers[*bad].name, "': the residual is not finite");
      if (log.rows() <= std::size_t(c.transient)) continue;
      if ((kept += m) > o.max_samples)
        detail::raise(lines.source(), "more than ", o.max_samples / m, " samples after the transient in all logs (",
                      m, " observer(s)): calibrate on fewer rows");
      for (std::size_t i = 0; i < m; ++i) values[i].push_back(evaluation.statistic(i));
    }
    CalibratedLog entry;
    entry.source = lines.source();
    entry.rows = log.rows();
    const std::size_t n = values.front().size();
    if (n == 0)
      detail::raise(lines.source(), "has ", log.rows(), " rows, none after the configuration's transient of ",
                    c.transient, " samples");
    entry.held_back = std::size_t(std::floor(o.hold_out * double(n)));
    entry.calibration = n - entry.held_back;
    for (std::size_t i = 0; i < m; ++i) {
      calibration[i].insert(calibration[i].end(), values[i].begin(), values[i].begin() + std::ptrdiff_t(entry.calibration));
      held_back[i].insert(held_back[i].end(), values[i].begin() + std::ptrdiff_t(entry.calibration), values[i].end());
    }
    out.logs.push_back(entry);
    if (out.observers.empty())
      for (const auto& e : evaluation.evaluations()) {
        ObserverCalibration oc;
        oc.name = e.name;
        oc.spectral_radius = e.spectral_radius;
        out.observers.push_back(oc);
      }
  }
  for (std::size_t i = 0; i < m; ++i) {
    auto& oc = out.observers[i];
    oc.gains_fingerprint = gains_fingerprint(c.observers[i].gains);
    try {
      if (o.rule.kind == Kind::FalseRate) {
        const auto t = calibrate_threshold(calibration[i], o.rule.value, o.confidence);
        oc.threshold = t.threshold;
        oc.calibration = t.calibration;
        oc.rate_bound = t.rate_bound;
      } else {
        oc.threshold = threshold_from_peak(calibration[i], o.rule.value);
        oc.calibration = exceedances(calibration[i], oc.threshold);
        oc.rate_bound = oc.calibration.interval(o.confidence).high;
      }
    } catch (const Error& e) {
      throw Error("observer '" + oc.name + "'", e.message());
    }
    if (!held_back[i].empty()) {
      oc.has_held_back = true;
      oc.held_back = exceedances(held_back[i], oc.threshold);
      oc.held_back_interval = oc.held_back.interval(o.confidence);
    }
  }
  return out;
}

bool held_back_contradicts(const ObserverCalibration& o, const CalibrationOptions& options) {
  return options.rule.kind == sfd::ThresholdRule::Kind::FalseRate && o.has_held_back &&
         o.held_back_interval.low > options.rule.value;
}

namespace {

nlohmann::json count_record(const ExceedanceCount& e, double confidence) {
  const auto ci = e.interval(confidence);
  return {{"samples", e.samples},
          {"exceedances", e.count},
          {"false_rate", e.rate()},
          {"correlation_time", e.correlation_time},
          {"effective_samples", e.effective_samples()},
          {"false_rate_bounds", {ci.low, ci.high}}};
}

}  // namespace

ThresholdsFile thresholds_file(const Config& c, const Calibration& cal, const CalibrationOptions& o) {
  ThresholdsFile f;
  f.plant_fingerprint = plant_fingerprint(c.plant, c.sample_time);
  f.sample_time = c.sample_time;
  f.rms_window = c.rms_window;
  f.transient = c.transient;
  if (o.rule.kind == sfd::ThresholdRule::Kind::FalseRate)
    f.rule = {{"false_rate", o.rule.value}, {"confidence", o.confidence}, {"hold_out", o.hold_out}};
  else
    f.rule = {{"max_factor", o.rule.value}, {"confidence", o.confidence}, {"hold_out", o.hold_out}};
  f.logs = nlohmann::json::array();
  for (const auto& l : cal.logs)
    f.logs.push_back({{"file", l.source}, {"rows", l.rows}, {"calibration", l.calibration}, {"held_back", l.held_back}});
  for (const auto& oc : cal.observers) {
    CalibratedThreshold t;
    t.observer = oc.name;
    t.gains_fingerprint = oc.gains_fingerprint;
    t.threshold = oc.threshold;
    t.evidence = {{"calibration", count_record(oc.calibration, o.confidence)},
                  {"false_rate_upper_bound", oc.rate_bound},
                  {"rho", oc.spectral_radius}};
    if (oc.has_held_back) t.evidence["held_back"] = count_record(oc.held_back, o.confidence);
    f.observers.push_back(std::move(t));
  }
  return f;
}

LogThresholds log_thresholds(const Config& c, const std::string& file, std::optional<double> threshold,
                             const std::string& scenario, std::uint64_t seed) {
  LogThresholds out;
  if (!file.empty()) {
    out.values = thresholds_from_file(c, file);
    out.source = "calibrated, " + file;
    return out;
  }
  if (threshold) {
    out.values.assign(c.observers.size(), *threshold);
    out.source = "--threshold";
    return out;
  }
  const auto& sc = c.scenario(scenario.empty() ? c.scenarios.front().name : scenario);
  out.values = observer_thresholds(c, sc, seed);
  if (sc.rule.kind == ThresholdRule::Kind::Fixed) {
    out.source = "scenario " + sc.name + ", fixed";
  } else {
    out.source = "scenario " + sc.name + "'s rule on simulated fault-free runs (seeds";
    for (auto s : calibration_seeds(sc, seed)) out.source += " " + std::to_string(s);
    out.source += ")";
  }
  return out;
}

}  // namespace sfd::app
