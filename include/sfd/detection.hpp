#pragma once
/// \file detection.hpp
/// Detection delay per fault event and missed-alarm rates per fault channel
/// (docs/method.md §5.1). With 5–10 % false alarms the first alarm after an onset is often
/// a false one, so the first of `c` consecutive alarms is reported as well.

#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "error.hpp"

namespace sfd {

/// One maximal run of samples where a fault channel is non-zero.
struct FaultEvent {
  std::size_t channel = 0;
  std::size_t onset = 0;  ///< first faulty sample
  std::size_t end = 0;    ///< last faulty sample
  bool detected = false;  ///< an alarm within [onset, end]
  std::size_t first_alarm = 0;   ///< valid when detected
  bool confirmed = false;        ///< c consecutive alarms starting within [onset, end]
  std::size_t confirmed_alarm = 0;  ///< first sample of those c alarms, valid when confirmed
  std::size_t delay() const { return first_alarm - onset; }
  std::size_t confirmed_delay() const { return confirmed_alarm - onset; }
};

/// Fault events of every channel with their detection delays. `active[j][k]`
/// says whether channel j is non-zero at k; `alarm[k]` whether an alarm is
/// raised at k. Events whose onset lies before `transient` are skipped.
/// Throws sfd::Error for unequal lengths or c = 0.
inline std::vector<FaultEvent> fault_events(const std::vector<bool>& alarm, const std::vector<std::vector<bool>>& active,
                                            std::size_t transient, std::size_t consecutive = 5) {
  if (consecutive == 0) detail::raise("consecutive", "must be >= 1");
  const std::size_t N = alarm.size();
  std::vector<FaultEvent> events;
  for (std::size_t j = 0; j < active.size(); ++j) {
    if (active[j].size() != N) detail::raise("active", "channel ", j, " has ", active[j].size(), " samples, the alarms have ", N);
    for (std::size_t k = 0; k < N;) {
      if (!active[j][k]) {
        ++k;
        continue;
      }
      FaultEvent e;
      e.channel = j;
      e.onset = k;
      while (k < N && active[j][k]) ++k;
      e.end = k - 1;
      if (e.onset < transient) continue;
      std::size_t run = 0;
      for (std::size_t i = e.onset; i < N; ++i) {
        if (alarm[i]) {
          if (!e.detected && i <= e.end) e.detected = true, e.first_alarm = i;
          if (++run == consecutive) {
            const std::size_t start = i + 1 - consecutive;
            if (start >= e.onset && start <= e.end) e.confirmed = true, e.confirmed_alarm = start;
            break;
          }
        } else {
          run = 0;
          if (i >= e.end) break;
        }
      }
      events.push_back(e);
    }
  }
  return events;
}

/// Missed-alarm rate of one fault channel: samples k ≥ transient with the
/// channel active and no alarm, over samples with the channel active. NaN if none.
inline double channel_missed_rate(const std::vector<bool>& alarm, const std::vector<bool>& active, std::size_t transient) {
  if (active.size() != alarm.size()) detail::raise("active", "has ", active.size(), " samples, the alarms have ", alarm.size());
  std::size_t faulty = 0, missed = 0;
  for (std::size_t k = transient; k < alarm.size(); ++k)
    if (active[k]) {
      ++faulty;
      missed += !alarm[k];
    }
  return faulty ? double(missed) / double(faulty) : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace sfd
