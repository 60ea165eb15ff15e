#pragma once
/// \file streaming_evaluation.hpp
/// Every observer of a configuration on u(k), y(k), one sample at a time: the
/// residuals, their evaluation (‖r‖ or its moving RMS) against each threshold,
/// the alarm statistics and a residual plot reduced as it goes. Simulations
/// written to files and recorded logs both run through it, so they are
/// evaluated by one piece of code, in memory that does not grow with the samples.

#include <optional>
#include <string>
#include <vector>

#include "sfd/alarm_events.hpp"
#include "sfd/evaluation.hpp"
#include "sfd/observer.hpp"
#include "sfd_app/config.hpp"
#include "sfd_app/csv.hpp"
#include "sfd_app/plots.hpp"
#include "sfd_app/simulation.hpp"

namespace sfd::app {

struct StreamingEvaluationOptions {
  std::vector<double> thresholds;  ///< per observer
  std::vector<std::size_t> fault_tails;  ///< per observer, FaultResidual::tail (empty: none counted)
  std::size_t fault_channels = 0;
  std::size_t transient = 0;
  int rms_window = 1;
  std::size_t recovery = 0;  ///< see AlarmEvaluator
  double sample_time = 0;    ///< for the recovery windows drawn in the plot
  std::size_t consecutive = 5;  ///< alarms in a row that confirm a detection or an alarm event
  std::size_t clear_after = 0;  ///< quiet samples in a row that clear an alarm event (0: consecutive)
  bool plot = true;             ///< reduce the residuals for figure() (a live monitor needs no plot)
};

class StreamingEvaluation {
 public:
  /// Throws sfd::Error for a threshold count that is not one per observer, or a
  /// negative or non-finite threshold.
  StreamingEvaluation(const Config& config, const StreamingEvaluationOptions& options);

  /// The next sample, at time t, with `active[j]` telling whether fault channel
  /// j is non-zero. Returns the index of an observer whose residual is not
  /// finite (the caller says where), else nothing.
  std::optional<std::size_t> add(double t, const VectorXd& u, const VectorXd& y, const std::vector<bool>& active);

  const VectorXd& residual(std::size_t observer) const { return residuals_[observer]; }
  /// Of the latest sample: the evaluated residual (‖r‖ or its moving RMS), whether
  /// it is an alarm (above r_t, after the transient), whether that alarm is
  /// confirmed (an alarm event confirmed and not cleared), and what changed in
  /// the observer's alarm events (AlarmEventTracker::Change bits).
  double statistic(std::size_t observer) const { return statistic_[observer]; }
  bool alarm(std::size_t observer) const { return alarm_[observer]; }
  bool confirmed_alarm(std::size_t observer) const { return tracker_[observer].confirmed_alarm(); }
  unsigned change(std::size_t observer) const { return change_[observer]; }
  const AlarmEventTracker& events(std::size_t observer) const { return tracker_[observer]; }
  double threshold(std::size_t observer) const { return o_.thresholds[observer]; }
  std::size_t samples() const { return k_; }
  /// Rates, per-fault missed rates and events so far, with name, threshold and ρ(Ã).
  std::vector<ObserverEvaluation> evaluations() const;
  Figure figure(const std::string& title) const;

 private:
  using Obs = DynamicObserver<>;
  StreamingEvaluationOptions o_;
  std::vector<ObserverEvaluation> observers_;  // name, threshold, ρ
  std::vector<Obs> obs_;
  std::vector<VectorXd> residuals_;
  std::vector<MovingRms> rms_;
  std::vector<AlarmEvaluator> eval_;
  std::vector<AlarmEventTracker> tracker_;
  std::vector<AlarmEventSummary> summary_;
  std::vector<double> statistic_;
  std::vector<bool> alarm_;
  std::vector<unsigned> change_;
  std::vector<StreamingSeries> plotted_;
  FaultIntervals faults_;
  bool signed_plot_ = true;
  bool scaled_outputs_ = false;  // the configuration has output_scales: r is in their units
  double first_t_ = 0, transient_end_t_ = 0, last_t_ = 0;
  std::size_t k_ = 0;
};

/// The cells of alarm_columns() for the latest sample.
void write_alarm_cells(CsvRowWriter& out, const StreamingEvaluation& evaluation, std::size_t observers);

}  // namespace sfd::app
