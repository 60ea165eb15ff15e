#pragma once
/// \file evaluation.hpp
/// The alarm statistics of one residual, one sample at a time (docs/method.md §5.1):
/// missed and false alarms, the missed rate of every fault channel, and every
/// fault event with its delays. Memory grows with the number of fault events,
/// not with the samples, so a simulation and a recorded log of any length are
/// evaluated by the same code and give the same numbers.

#include <algorithm>
#include <cstddef>
#include <limits>
#include <vector>

#include "alarms.hpp"
#include "error.hpp"

namespace sfd {

/// One maximal run of samples where a fault channel is non-zero. With 5–10 %
/// false alarms the first alarm after an onset is often a false one, so the
/// first of `c` consecutive alarms is reported as well.
struct FaultEvent {
  std::size_t channel = 0;
  std::size_t onset = 0;  ///< first faulty sample
  std::size_t end = 0;    ///< last faulty sample
  bool detected = false;  ///< an alarm within [onset, end]
  std::size_t first_alarm = 0;      ///< valid when detected
  bool confirmed = false;           ///< c consecutive alarms starting within [onset, end]
  std::size_t confirmed_alarm = 0;  ///< first sample of those c alarms, valid when confirmed
  /// The alarm was already on at the sample before the onset (a previous
  /// fault's tail, a false alarm in progress) and stayed on through the whole
  /// event: it tells nothing about this fault, so the event is neither detected
  /// nor missed. An alarm that was on at the onset and went quiet inside the
  /// event is searched for from then on.
  bool masked = false;
  std::size_t delay() const { return first_alarm - onset; }
  std::size_t confirmed_delay() const { return confirmed_alarm - onset; }
};

/// How each sample counts in the rates: 1 faulty, 0 fault-free, 2 neither (one
/// of the `recovery` fault-free samples after a faulty one, where the residual
/// is still settling), for a whole record at once; AlarmEvaluator applies the
/// same rule one sample at a time.
inline std::vector<unsigned char> sample_classes(const std::vector<bool>& faulty, std::size_t recovery) {
  std::vector<unsigned char> out(faulty.size());
  bool seen = false;
  std::size_t last = 0;
  for (std::size_t k = 0; k < faulty.size(); ++k) {
    if (faulty[k]) seen = true, last = k, out[k] = 1;
    else out[k] = seen && k - last <= recovery ? 2 : 0;
  }
  return out;
}

class AlarmEvaluator {
 public:
  /// `channels` fault channels; samples k < transient are not counted, nor
  /// events with an onset before it; `consecutive` alarms in a row confirm a
  /// detection. The `recovery` fault-free samples after the last faulty one
  /// are not counted either (an alarm there is the residual settling, not a
  /// false alarm); 0 counts every fault-free sample. Throws sfd::Error for
  /// consecutive = 0.
  AlarmEvaluator(std::size_t channels, std::size_t transient, std::size_t consecutive = 5, std::size_t recovery = 0)
      : transient_(transient), consecutive_(consecutive), recovery_(recovery), faulty_(channels, 0),
        missed_(channels, 0), was_active_(channels, false) {
    if (consecutive == 0) detail::raise("consecutive", "must be >= 1");
  }

  /// Sample k (the next one): whether an alarm is raised, and which channels are
  /// non-zero (`active[j]`, one entry per channel). Throws sfd::Error for a wrong count.
  void add(bool alarm, const std::vector<bool>& active) {
    if (active.size() != faulty_.size())
      detail::raise("active", active.size(), " fault channel(s) at sample ", k_, ", expected ", faulty_.size());
    bool any = false;
    for (std::size_t j = 0; j < active.size(); ++j) {
      any = any || active[j];
      if (was_active_[j] && !active[j]) close(j);  // the event ended at k − 1
      if (active[j] && !was_active_[j] && k_ >= transient_) {
        Pending e;
        e.event.channel = j;
        e.event.onset = k_;
        e.event.masked = e.masking = previous_alarm_;
        pending_.push_back(e);
      }
      was_active_[j] = active[j];
      if (k_ >= transient_ && active[j]) {
        ++faulty_[j];
        missed_[j] += !alarm;
      }
    }
    const bool recovering = !any && seen_fault_ && k_ - last_faulty_ <= recovery_;
    if (!any && seen_fault_ && last_faulty_ + 1 == k_) in_tail_ = true, tail_start_ = k_, tail_quiet_ = 0;
    if (any && in_tail_) {  // the next fault cut the tail: it lasted up to here
      longest_tail_ = std::max(longest_tail_, k_ - tail_quiet_ - tail_start_);
      in_tail_ = false;
    }
    if (any) seen_fault_ = true, last_faulty_ = k_;
    const bool counted_false = k_ >= transient_ && !any && !recovering && alarm;
    within_false_ += counted_false && seen_fault_ && k_ - last_faulty_ <= within_;
    if (k_ >= transient_) {
      if (any) {
        ++rates_.faulty;
        rates_.missed += !alarm;
      } else if (!recovering) {
        ++rates_.fault_free;
        rates_.false_alarms += alarm;
      }
    }
    if (in_tail_) {  // the residual settling after a fault: until `consecutive` quiet samples in a row
      if (alarm) {
        tail_quiet_ = 0;
        tail_false_alarms_ += counted_false;
      } else if (++tail_quiet_ == consecutive_) {
        longest_tail_ = std::max(longest_tail_, k_ + 1 - consecutive_ - tail_start_);
        in_tail_ = false;
      }
    }
    bool settled = false;
    for (auto& p : pending_) {
      step(p, alarm);
      settled = settled || (p.done && p.closed);
    }
    if (settled) settle();
    previous_alarm_ = alarm;
    ++k_;
  }

  std::size_t samples() const { return k_; }
  const AlarmRates& rates() const { return rates_; }

  /// The longest tail: fault-free samples after a fault ends before the alarm
  /// is quiet for `consecutive` samples in a row (a tail the next fault or the
  /// record's end cuts counts up to its last alarm). The recovery window that would leave the residual's
  /// settling out of the false alarms.
  std::size_t longest_tail() const {
    return in_tail_ ? std::max(longest_tail_, k_ - tail_quiet_ - tail_start_) : longest_tail_;
  }
  /// The false alarms counted inside those tails (of rates().false_alarms).
  std::size_t tail_false_alarms() const { return tail_false_alarms_; }

  /// Also count the false alarms that come within `samples` after a faulty sample
  /// (a tail known in advance, such as the faults' own residual's: the tools' fault tail).
  void count_false_alarms_within(std::size_t samples) { within_ = samples; }
  /// Those false alarms (of rates().false_alarms); 0 unless asked for.
  std::size_t false_alarms_within() const { return within_false_; }

  /// Missed rate per channel: faulty samples without alarm over faulty samples;
  /// NaN for a channel that was never active after the transient.
  std::vector<double> channel_missed() const {
    std::vector<double> out;
    for (std::size_t j = 0; j < faulty_.size(); ++j)
      out.push_back(faulty_[j] ? double(missed_[j]) / double(faulty_[j]) : std::numeric_limits<double>::quiet_NaN());
    return out;
  }

  /// Every event so far, by channel and onset; one still open at the last
  /// sample ends there.
  std::vector<FaultEvent> events() const {
    std::vector<FaultEvent> out = finished_;
    for (const auto& p : pending_) {
      FaultEvent e = p.event;
      if (!p.closed) e.end = k_ == 0 ? 0 : k_ - 1;
      out.push_back(e);
    }
    std::sort(out.begin(), out.end(), [](const FaultEvent& a, const FaultEvent& b) {
      return a.channel != b.channel ? a.channel < b.channel : a.onset < b.onset;
    });
    return out;
  }

 private:
  struct Pending {
    FaultEvent event;
    std::size_t run = 0;      // alarms in a row since the onset
    bool closed = false;      // the channel went back to zero: event.end is known
    bool quiet_at_k = false;  // no alarm at the latest sample (that could be the end)
    bool done = false;        // nothing later can change the event
    bool masking = false;     // the alarm that was on at the onset has not gone quiet yet
  };

  // The channel went to zero at k: its open event ended at k − 1.
  void close(std::size_t channel) {
    for (auto& p : pending_)
      if (!p.closed && p.event.channel == channel) {
        p.closed = true;
        p.event.end = k_ - 1;
        if (p.quiet_at_k) p.done = true;  // quiet on its last sample: the search stops there
      }
    settle();
  }

  // Settled events (end known, search over) leave the working list.
  void settle() {
    pending_.erase(std::remove_if(pending_.begin(), pending_.end(),
                                  [&](const Pending& p) {
                                    if (p.done && p.closed) finished_.push_back(p.event);
                                    return p.done && p.closed;
                                  }),
                   pending_.end());
  }

  // Sample k_ for one event: first alarm inside the event, then the first run
  // of `consecutive` alarms, which confirms it if the run starts inside.
  void step(Pending& p, bool alarm) {
    if (p.done) return;
    const bool inside = !p.closed;  // an open event contains k_
    if (p.masking) {
      if (alarm && inside) return;  // still the alarm from before the onset
      p.masking = p.event.masked = !inside;  // quiet inside the event: searched from here; else masked throughout
      if (!inside) {
        p.done = true;
        return;
      }
    }
    if (alarm) {
      p.quiet_at_k = false;
      if (!p.event.detected && inside) p.event.detected = true, p.event.first_alarm = k_;
      if (++p.run == consecutive_) {
        const std::size_t start = k_ + 1 - consecutive_;
        if (inside || start <= p.event.end) p.event.confirmed = true, p.event.confirmed_alarm = start;
        p.done = true;
      }
    } else {
      p.run = 0;
      p.quiet_at_k = true;
      if (!inside) p.done = true;  // quiet after the end: no run can start inside any more
    }
  }

  std::size_t transient_, consecutive_, recovery_, k_ = 0;
  bool seen_fault_ = false, previous_alarm_ = false, in_tail_ = false;
  std::size_t tail_start_ = 0, tail_quiet_ = 0, longest_tail_ = 0, tail_false_alarms_ = 0;
  std::size_t within_ = 0, within_false_ = 0;
  std::size_t last_faulty_ = 0;  // the latest sample with any fault active, valid when seen_fault_
  AlarmRates rates_;
  std::vector<std::size_t> faulty_, missed_;
  std::vector<bool> was_active_;
  std::vector<Pending> pending_;
  std::vector<FaultEvent> finished_;
};

}  // namespace sfd
