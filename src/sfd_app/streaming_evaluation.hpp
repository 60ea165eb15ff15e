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

#include "sfd/evaluation.hpp"
#include "sfd/observer.hpp"
#include "sfd_app/config.hpp"
#include "sfd_app/plots.hpp"
#include "sfd_app/simulation.hpp"

namespace sfd::app {

struct StreamingEvaluationOptions {
  std::vector<double> thresholds;  ///< per observer
  std::size_t fault_channels = 0;
  std::size_t transient = 0;
  int rms_window = 1;
  std::size_t recovery = 0;  ///< see AlarmEvaluator
  double sample_time = 0;    ///< for the recovery windows drawn in the plot
  std::size_t consecutive = 5;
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
  std::vector<StreamingSeries> plotted_;
  FaultIntervals faults_;
  bool signed_plot_ = true;
  double first_t_ = 0, transient_end_t_ = 0, last_t_ = 0;
  std::size_t k_ = 0;
};

}  // namespace sfd::app
