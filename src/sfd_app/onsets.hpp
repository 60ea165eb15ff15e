#pragma once
/// \file onsets.hpp
/// A scenario's faults at other moments: the whole fault pattern moved to
/// another onset (every segment by the same number of samples), drawn where a
/// user's faults can come, and a scenario of several faults split into one
/// fault at a time (docs/method.md §6.2).

#include <cstdint>
#include <vector>

#include "sfd_app/config.hpp"

namespace sfd::app {

/// The shifts s for which the pattern's first onset lands in the scenario's
/// "onsets" range (default: after the transient) and its last faulty sample
/// inside the run. Empty (low > high) for a scenario without faults or a
/// pattern longer than the room it has.
struct ShiftRange {
  int low = 0, high = -1;
  bool empty() const { return low > high; }
  int count() const { return empty() ? 0 : high - low + 1; }
};
ShiftRange onset_shifts(const Scenario& sc, const Config& c);
/// The same for the segments of one fault channel alone (onset_draw "each_fault").
ShiftRange channel_shifts(const Scenario& sc, std::size_t channel, const Config& c);

/// The scenario with every fault segment moved by `shift` samples (cut at the
/// end of the run), named "name+shift".
Scenario shifted(const Scenario& sc, int shift, int samples);

/// Throws sfd::Error (naming `option`) if moving every scenario's faults by
/// `shift` samples would start one after the run's last sample, so that a
/// table of moved faults would count none; the message gives the largest
/// shift that keeps every onset inside.
void check_shift(const Config& c, int shift, const char* option);

/// `count` shifts spread over the range: one drawn (from `seed`) in each of
/// `count` equal strata, so that every part of the range is trained on.
/// Empty when the range is.
std::vector<int> spread_shifts(const ShiftRange& range, int count, std::uint64_t seed);

/// One shift drawn uniformly from the range (from `seed`); the range must not be empty.
int drawn_shift(const ShiftRange& range, std::uint64_t seed);

/// The scenario's faults at onsets drawn from `seed` as its onset_draw says: the
/// whole pattern by one shift, or each fault channel by its own (faults then come
/// in any order and spacing). The scenario itself when it has no fault.
Scenario drawn_onsets(const Scenario& sc, const Config& c, std::uint64_t seed);

/// `count` copies of the scenario at onsets spread over their range (training):
/// the pattern, or each fault channel, one shift per stratum; with each_fault
/// the channels' strata are paired in a drawn order, so that the copies hold the
/// faults in different orders. Empty for a scenario without faults.
std::vector<Scenario> spread_onsets(const Scenario& sc, const Config& c, int count, std::uint64_t seed);

/// A copy per fault channel with segments, holding that channel's faults
/// only (named "name/fault"), when the scenario has faults on two channels or
/// more; else nothing. One fault's residual tail then cannot credit another's alarm.
std::vector<Scenario> single_faults(const Scenario& sc, const std::vector<std::string>& fault_names);

}  // namespace sfd::app
