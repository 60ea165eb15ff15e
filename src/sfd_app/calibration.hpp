#pragma once
/// \file calibration.hpp
/// Thresholds from fault-free logs of the machine itself (sfd-calibrate): every
/// observer run on each log, its evaluated residual after the transient split
/// into a calibration part and a held-back part, r_t set on the first by the
/// threshold rule, and the false rate it gives checked on the second.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "sfd/false_rate_bound.hpp"
#include "sfd/threshold.hpp"
#include "sfd_app/config.hpp"
#include "sfd_app/log_reader.hpp"

namespace sfd::app {

struct CalibrationOptions {
  LogColumns columns;
  /// FalseRate: r_t with a false rate ≤ value at `confidence` (false_rate_bound.hpp);
  /// PeakFactor: value × the largest evaluated residual. Fixed is refused.
  sfd::ThresholdRule rule{sfd::ThresholdRule::Kind::FalseRate, 0.01};
  double confidence = 0.95;
  double hold_out = 0.5;  ///< the last fraction of each log's samples after the transient, held back; 0: none
  /// At most this many evaluated samples in memory over all logs and observers.
  std::size_t max_samples = 50'000'000;
};

struct CalibratedLog {
  std::string source;
  std::size_t rows = 0, calibration = 0, held_back = 0;  ///< samples of each part, per observer
};

struct ObserverCalibration {
  std::string name, gains_fingerprint;
  double spectral_radius = 0;
  double threshold = 0;
  ExceedanceCount calibration;  ///< its exceedances of r_t on the calibration part
  double rate_bound = 1;        ///< FalseRate: the upper bound at the confidence (≤ the target)
  bool has_held_back = false;
  ExceedanceCount held_back;    ///< on the held-back part
  RateInterval held_back_interval;
};

struct Calibration {
  std::vector<CalibratedLog> logs;
  std::vector<ObserverCalibration> observers;
};

/// Throws sfd::Error for a bad log (naming file, line and column), a rule or
/// option out of range, logs with no sample after the transient, too many
/// samples for memory, or too few to show the rate (false_rate_bound.hpp).
Calibration calibrate_on_logs(const Config& config, const std::vector<std::filesystem::path>& logs,
                              const CalibrationOptions& options);

/// Whether the held-back part contradicts the target rate: its rate's lower
/// bound at the confidence lies above the target.
bool held_back_contradicts(const ObserverCalibration& o, const CalibrationOptions& options);

/// The thresholds file of a calibration, with its evidence.
ThresholdsFile thresholds_file(const Config& config, const Calibration& calibration, const CalibrationOptions& options);

/// Where the thresholds of a run on recorded data come from, in this order: a
/// thresholds file of sfd-calibrate, one --threshold for every observer, or
/// `scenario`'s rule (fixed, or calibrated on the configuration's simulated
/// fault-free runs from `seed`; empty: the first scenario). `source` says which.
struct LogThresholds {
  std::vector<double> values;  ///< per observer of the configuration
  std::string source;
};

LogThresholds log_thresholds(const Config& config, const std::string& thresholds_file, std::optional<double> threshold,
                             const std::string& scenario, std::uint64_t seed);

}  // namespace sfd::app
