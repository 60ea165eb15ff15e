#pragma once
/// \file alarm_events.hpp
/// Alarm samples grouped into alarm events, causally and one sample at a time,
/// without ground truth: what a monitor on a live machine can say at sample k.
/// Allocation-free and exception-free, so it runs on firmware beside the observer.
///
/// An event starts at the first alarm while none is open. It is confirmed at
/// the sample that completes `confirm` alarms in a row inside it, and cleared
/// at the sample that completes `clear` quiet samples in a row. An event that
/// clears unconfirmed was a crossing, the kind a false-alarm rate counts.

#include <cstddef>

namespace sfd {

class AlarmEventTracker {
 public:
  /// What changed at a sample; several bits at once when confirm or clear is 1.
  enum Change : unsigned { None = 0, Started = 1, Confirmed = 2, Cleared = 4 };

  /// confirm and clear below 1 are taken as 1.
  explicit AlarmEventTracker(std::size_t confirm = 5, std::size_t clear = 5) noexcept
      : confirm_(confirm ? confirm : 1), clear_(clear ? clear : 1) {}

  /// The next sample: whether its statistic is above the threshold, and the
  /// statistic itself (kept as the event's peak). Returns the changes.
  unsigned add(bool alarm, double statistic = 0) noexcept {
    unsigned change = None;
    if (alarm) {
      if (!open_) {
        open_ = true, confirmed_ = false, start_ = k_, run_ = 0, peak_ = statistic, alarms_ = 0;
        change |= Started;
      }
      quiet_ = 0;
      ++alarms_;
      last_alarm_ = k_;
      if (statistic > peak_) peak_ = statistic;
      if (++run_ >= confirm_ && !confirmed_) {
        confirmed_ = true, confirmed_at_ = k_;
        change |= Confirmed;
      }
    } else if (open_) {
      run_ = 0;
      if (++quiet_ >= clear_) {
        open_ = false, cleared_at_ = k_;
        change |= Cleared;
      }
    }
    ++k_;
    return change;
  }

  std::size_t samples() const noexcept { return k_; }
  bool open() const noexcept { return open_; }
  /// Of the event open now, or of the last one after it cleared:
  bool confirmed() const noexcept { return confirmed_; }
  std::size_t start() const noexcept { return start_; }                ///< its first alarm
  std::size_t confirmed_at() const noexcept { return confirmed_at_; }  ///< valid when confirmed()
  std::size_t cleared_at() const noexcept { return cleared_at_; }      ///< valid once it cleared
  std::size_t last_alarm() const noexcept { return last_alarm_; }
  std::size_t alarms() const noexcept { return alarms_; }  ///< alarm samples inside it
  double peak() const noexcept { return peak_; }           ///< the largest statistic inside it
  /// Confirmed and not yet cleared: the "confirmed alarm" a residual CSV writes.
  bool confirmed_alarm() const noexcept { return open_ && confirmed_; }

 private:
  std::size_t confirm_, clear_;
  std::size_t k_ = 0, start_ = 0, confirmed_at_ = 0, cleared_at_ = 0, last_alarm_ = 0, alarms_ = 0;
  std::size_t run_ = 0, quiet_ = 0;
  bool open_ = false, confirmed_ = false;
  double peak_ = 0;
};

}  // namespace sfd
