#include "sfd_app/streaming_evaluation.hpp"

#include <cmath>

#include "sfd/error_dynamics.hpp"
#include "sfd/stability.hpp"

namespace sfd::app {

namespace {

// One counted sample into an observer's alarm-event summary. The tracker counts
// from the transient (`offset`), the summary from the run's first sample.
void summarise(AlarmEventSummary& sum, const AlarmEventTracker& tr, unsigned change, bool alarm, std::size_t offset) {
  ++sum.evaluated;
  sum.alarm_samples += alarm;
  sum.events += (change & AlarmEventTracker::Started) != 0;
  if (change & AlarmEventTracker::Confirmed) {
    ++sum.confirmed_events;
    if (sum.confirmed.size() < AlarmEventSummary::listed)
      sum.confirmed.push_back({offset + tr.start(), offset + tr.confirmed_at(), 0, false, 0});
  }
  // The last listed event is the tracker's, until it clears.
  if (sum.confirmed.empty() || sum.confirmed.back().cleared || sum.confirmed.back().start != offset + tr.start()) return;
  sum.confirmed.back().peak = tr.peak();
  if (change & AlarmEventTracker::Cleared)
    sum.confirmed.back().cleared = true, sum.confirmed.back().cleared_at = offset + tr.cleared_at();
}

}  // namespace

StreamingEvaluation::StreamingEvaluation(const Config& c, const StreamingEvaluationOptions& o) : o_(o) {
  if (o.thresholds.size() != c.observers.size())
    detail::raise("threshold", o.thresholds.size(), " threshold(s) for ", c.observers.size(), " observer(s)");
  const auto model = nominal_model(c.plant);
  for (std::size_t i = 0; i < c.observers.size(); ++i) {
    const auto& spec = c.observers[i];
    const double t = o.thresholds[i];
    if (!std::isfinite(t) || t < 0)
      detail::raise("threshold", "observer '", spec.name, "': must be finite and >= 0, got ", t);
    obs_.emplace_back(model, spec.gains);
    ObserverEvaluation e;
    e.name = spec.name;
    e.threshold = t;
    e.spectral_radius = spectral_radius(error_dynamics(model, spec.gains).A);
    observers_.push_back(e);
  }
  residuals_.assign(obs_.size(), VectorXd::Zero(c.plant.p()));
  rms_.assign(obs_.size(), MovingRms(o.rms_window));
  eval_.assign(obs_.size(), AlarmEvaluator(o.fault_channels, o.transient, o.consecutive, o.recovery));
  if (!o.fault_tails.empty() && o.fault_tails.size() != obs_.size())
    detail::raise("fault_tails", o.fault_tails.size(), " for ", obs_.size(), " observer(s)");
  for (std::size_t i = 0; i < o.fault_tails.size(); ++i) {
    eval_[i].count_false_alarms_within(o.fault_tails[i]);
    observers_[i].fault_tail = o.fault_tails[i];
  }
  tracker_.assign(obs_.size(), AlarmEventTracker(o.consecutive, o.clear_after ? o.clear_after : o.consecutive));
  summary_.resize(obs_.size());
  statistic_.assign(obs_.size(), 0.0);
  alarm_.assign(obs_.size(), false);
  change_.assign(obs_.size(), 0u);
  plotted_.resize(obs_.size());
  signed_plot_ = c.plant.p() == 1 && o.rms_window == 1;  // otherwise plot what is evaluated
  scaled_outputs_ = has_output_scales(c.output_scales);
}

std::optional<std::size_t> StreamingEvaluation::add(double t, const VectorXd& u, const VectorXd& y,
                                                    const std::vector<bool>& active) {
  bool faulty = false;
  for (bool a : active) faulty = faulty || a;
  if (k_ == 0) first_t_ = t;
  if (k_ + 1 == o_.transient) transient_end_t_ = t;
  last_t_ = t;
  faults_.add(t, faulty);
  for (std::size_t i = 0; i < obs_.size(); ++i) {
    residuals_[i] = obs_[i].step(u, y);
    const double norm = residuals_[i].norm();
    if (!std::isfinite(norm)) return i;
    const double evaluated = o_.rms_window > 1 ? rms_[i](norm) : norm;
    const bool alarm = evaluated > o_.thresholds[i];
    eval_[i].add(alarm, active);
    const bool counted = k_ >= o_.transient;
    statistic_[i] = evaluated;
    alarm_[i] = counted && alarm;
    change_[i] = counted ? tracker_[i].add(alarm, evaluated) : 0u;
    if (counted) summarise(summary_[i], tracker_[i], change_[i], alarm, o_.transient);
    if (o_.plot) plotted_[i].add(t, signed_plot_ ? residuals_[i](0) : evaluated, counted && alarm, counted);
  }
  ++k_;
  return std::nullopt;
}

std::vector<ObserverEvaluation> StreamingEvaluation::evaluations() const {
  std::vector<ObserverEvaluation> out = observers_;
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i].rates = eval_[i].rates();
    out[i].channel_missed = eval_[i].channel_missed();
    out[i].events = eval_[i].events();
    out[i].longest_tail = eval_[i].longest_tail();
    out[i].tail_false_alarms = eval_[i].tail_false_alarms();
    out[i].fault_tail_false_alarms = eval_[i].false_alarms_within();
    out[i].alarm_events = summary_[i];
  }
  return out;
}

void write_alarm_cells(CsvRowWriter& out, const StreamingEvaluation& evaluation, std::size_t observers) {
  for (std::size_t i = 0; i < observers; ++i) out.index(evaluation.alarm(i) ? 1 : 0);
  for (std::size_t i = 0; i < observers; ++i) out.index(evaluation.confirmed_alarm(i) ? 1 : 0);
}

Figure StreamingEvaluation::figure(const std::string& title) const {
  ResidualPlot plot;
  plot.title = title;
  plot.faults = faults_.intervals();
  for (const auto& [from, to] : plot.faults)  // the samples after the fault's last one, within the record
    if (o_.recovery > 0 && to < last_t_)
      plot.recovery.push_back({to + o_.sample_time, std::min(last_t_, to + double(o_.recovery) * o_.sample_time)});
  if (o_.transient > 0 && k_ > 0) plot.transient = {first_t_, k_ >= o_.transient ? transient_end_t_ : last_t_};
  plot.signed_residual = signed_plot_;
  plot.rms = o_.rms_window > 1;
  plot.ground_truth = o_.fault_channels > 0;
  if (scaled_outputs_) plot.units = "units of output_scales";
  const auto evaluated = evaluations();
  for (std::size_t i = 0; i < evaluated.size(); ++i) {
    ResidualPanel p;
    p.evaluation = evaluated[i];
    plotted_[i].output(p.residual, p.alarms, p.peak);
    plot.panels.push_back(std::move(p));
  }
  return residual_figure(plot);
}

}  // namespace sfd::app
