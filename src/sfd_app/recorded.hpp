#pragma once
/// \file recorded.hpp
/// Observers on recorded data: a log of measured u(k), y(k) streamed row by row
/// (memory does not grow with its length), residuals streamed out, and — given
/// ground-truth fault columns — the same evaluation a simulation gets: alarm
/// rates, missed rate per fault, delays per fault event, and the plot.

#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "sfd_app/config.hpp"
#include "sfd_app/line_source.hpp"
#include "sfd_app/log_reader.hpp"
#include "sfd_app/output_file.hpp"
#include "sfd_app/simulation.hpp"
#include "sfd_app/svg.hpp"

namespace sfd::app {

struct RecordedOptions : LogColumns {
  std::vector<double> thresholds;          ///< per observer: alarm when ‖r(k)‖ (or its moving RMS) > threshold
  std::size_t transient = 0;
  int rms_window = 1;                      ///< evaluate the moving RMS of ‖r‖ over this many samples, as simulations do
  std::size_t consecutive = 5;             ///< alarms in a row that confirm a detection or an alarm event
  std::size_t recovery = 0;                ///< fault-free samples after a fault left out of the false-alarm rate
};

struct RecordedSummary {
  std::size_t rows = 0;
  std::vector<ObserverEvaluation> observers;  ///< rates, per-fault rates and events: meaningful with fault columns
  Figure plot;                                ///< the residuals, reduced while streaming
};

/// Runs every observer of `config` on the log `in` (`source` names it in
/// messages) and writes k, [t,] r_<observer>…, alarm_<observer>…,
/// confirmed_<observer>… to `residuals` (not committed).
/// Throws sfd::Error naming source, line and column for a missing column (and
/// listing those found), a non-numeric or non-finite cell, or a time step off
/// sample_time by more than the tolerance.
RecordedSummary run_recorded(const Config& config, LineSource& in, const std::string& source,
                             OutputFile& residuals, const RecordedOptions& options);
RecordedSummary run_recorded(const Config& config, std::istream& in, const std::string& source,
                             OutputFile& residuals, const RecordedOptions& options);

/// The same from a file ("-": standard input) into `residuals` (not committed).
/// Refuses residuals that are the input.
RecordedSummary run_recorded(const Config& config, const std::filesystem::path& input, OutputFile& residuals,
                             const RecordedOptions& options);

/// The same from file to file: "-" reads standard input, writes standard
/// output. Refuses an output that is the input.
RecordedSummary run_recorded(const Config& config, const std::filesystem::path& input,
                             const std::filesystem::path& output, const RecordedOptions& options);

}  // namespace sfd::app
