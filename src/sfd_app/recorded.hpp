#pragma once
/// \file recorded.hpp
/// Observers on recorded data: a CSV of measured u(k), y(k) streamed row by row
/// (bounded memory for any length), residuals streamed out, and alarm rates
/// when ground-truth fault columns are given.

#include <filesystem>
#include <string>
#include <vector>

#include "sfd/alarms.hpp"
#include "sfd_app/config.hpp"

namespace sfd::app {

struct RecordedOptions {
  std::vector<std::string> u_columns;      ///< one per plant input, in order
  std::vector<std::string> y_columns;      ///< one per plant output, in order
  std::vector<std::string> fault_columns;  ///< optional ground truth: non-zero means faulty
  std::string time_column;                 ///< optional: checked to advance by sample_time
  std::vector<double> thresholds;          ///< per observer: alarm when ‖r(k)‖ (or its moving RMS) > threshold
  std::size_t transient = 0;
  int rms_window = 1;                      ///< evaluate the moving RMS of ‖r‖ over this many samples, as simulations do
};

struct RecordedSummary {
  std::size_t rows = 0;
  std::vector<std::string> observers;
  std::vector<AlarmRates> rates;  ///< per observer; meaningful with fault columns
};

/// Runs every observer of `config` on `input`, writes k, [t,] r_<observer>…
/// to `output` (through a temporary file, renamed when complete). Throws
/// sfd::Error naming file, row and column for a missing column, a non-numeric
/// or non-finite cell, or a time step other than sample_time.
RecordedSummary run_recorded(const Config& config, const std::filesystem::path& input,
                             const std::filesystem::path& output, const RecordedOptions& options);

}  // namespace sfd::app
