#include "sfd_app/onsets.hpp"

#include <algorithm>
#include <climits>

#include "sfd/error.hpp"
#include "sfd/noise.hpp"

namespace sfd::app {

namespace {

/// [first, last] widened to cover every segment of `channel`.
void widen(int& first, int& last, const std::vector<FaultSegment>& channel) {
  for (const auto& seg : channel) first = std::min(first, seg.from), last = std::max(last, seg.to);
}

/// The shifts that put a block of segments (its first onset `first`, its last
/// faulty sample `last`) with its onset in the scenario's range and its end inside the run.
ShiftRange block_shifts(int first, int last, const Scenario& sc, const Config& c) {
  if (first == INT_MAX) return {};
  const int low = sc.onsets ? (*sc.onsets)[0] : c.transient;
  const int high = std::min(sc.onsets ? (*sc.onsets)[1] : c.samples - 1, c.samples - 1 - (last - first));
  return {low - first, high - first};
}

/// Every segment of channel j moved by shifts[j] (cut at the end of the run).
Scenario shifted_channels(const Scenario& sc, const std::vector<int>& shifts, int samples) {
  Scenario out = sc;
  out.references.clear();
  std::string tag;
  for (std::size_t j = 0; j < out.faults.size(); ++j) {
    if (out.faults[j].empty()) continue;
    tag += (tag.empty() ? "" : "_") + std::string(shifts[j] < 0 ? "" : "+") + std::to_string(shifts[j]);
    std::vector<FaultSegment> kept;
    for (auto seg : out.faults[j]) {
      seg.from += shifts[j];
      seg.to = std::min(seg.to + shifts[j], samples - 1);
      if (seg.from < samples && seg.to >= 0) kept.push_back(seg);
    }
    out.faults[j] = kept;
  }
  out.name = sc.name + tag;  // each channel's shift with its sign: "both-448_+986"
  return out;
}

bool has_faults(const Scenario& sc) {
  return std::any_of(sc.faults.begin(), sc.faults.end(), [](const auto& f) { return !f.empty(); });
}

/// A seed of its own for each fault channel, so that the channels' draws are independent.
std::uint64_t channel_seed(std::uint64_t seed, std::size_t channel) {
  return seed + 0x9E3779B97F4A7C15ull * std::uint64_t(channel + 1);
}

}  // namespace

ShiftRange onset_shifts(const Scenario& sc, const Config& c) {
  int first = INT_MAX, last = INT_MIN;
  for (const auto& channel : sc.faults) widen(first, last, channel);
  return block_shifts(first, last, sc, c);
}

ShiftRange channel_shifts(const Scenario& sc, std::size_t channel, const Config& c) {
  int first = INT_MAX, last = INT_MIN;
  widen(first, last, sc.faults[channel]);
  return block_shifts(first, last, sc, c);
}

Scenario shifted(const Scenario& sc, int shift, int samples) {
  Scenario out = shifted_channels(sc, std::vector<int>(sc.faults.size(), shift), samples);
  out.name = sc.name + (shift < 0 ? "" : "+") + std::to_string(shift);
  return out;
}

void check_shift(const Config& c, int shift, const char* option) {
  int latest = -1;  // the latest onset of any fault segment
  const Scenario* at = nullptr;
  for (const auto& sc : c.scenarios)
    for (const auto& channel : sc.faults)
      for (const auto& seg : channel)
        if (seg.from > latest) latest = seg.from, at = &sc;
  if (at && latest + shift > c.samples - 1)
    detail::raise(option, "moves the fault of scenario '", at->name, "' starting at sample ", latest, " to ",
                  latest + shift, ", after the run's last sample ", c.samples - 1,
                  ": the largest shift that keeps every fault onset inside the run is ", c.samples - 1 - latest);
}

std::vector<int> spread_shifts(const ShiftRange& range, int count, std::uint64_t seed) {
  std::vector<int> out;
  if (range.empty() || count < 1) return out;
  sfd::UniformNoise draw(seed ^ 0x5EED0F0A5E75ull);
  const double width = double(range.count()) / count;
  for (int i = 0; i < count; ++i) {
    const int s = range.low + int((i + draw.unit()) * width);
    out.push_back(std::min(s, range.high));
  }
  return out;
}

int drawn_shift(const ShiftRange& range, std::uint64_t seed) { return spread_shifts(range, 1, seed).front(); }

Scenario drawn_onsets(const Scenario& sc, const Config& c, std::uint64_t seed) {
  if (!has_faults(sc)) return sc;
  if (sc.onset_draw == Scenario::OnsetDraw::Pattern) {
    const ShiftRange range = onset_shifts(sc, c);
    return range.empty() ? sc : shifted(sc, drawn_shift(range, seed), c.samples);
  }
  std::vector<int> shifts(sc.faults.size(), 0);
  for (std::size_t j = 0; j < sc.faults.size(); ++j) {
    const ShiftRange range = channel_shifts(sc, j, c);  // refused empty at load; kept in place if it were
    if (!range.empty()) shifts[j] = drawn_shift(range, channel_seed(seed, j));
  }
  return shifted_channels(sc, shifts, c.samples);
}

std::vector<Scenario> spread_onsets(const Scenario& sc, const Config& c, int count, std::uint64_t seed) {
  std::vector<Scenario> out;
  if (!has_faults(sc) || count < 1) return out;
  if (sc.onset_draw == Scenario::OnsetDraw::Pattern) {
    for (int s : spread_shifts(onset_shifts(sc, c), count, seed)) out.push_back(shifted(sc, s, c.samples));
    return out;
  }
  std::vector<std::vector<int>> per_channel(sc.faults.size(), std::vector<int>(std::size_t(count), 0));
  bool first_channel = true;
  for (std::size_t j = 0; j < sc.faults.size(); ++j) {
    if (sc.faults[j].empty()) continue;
    auto shifts = spread_shifts(channel_shifts(sc, j, c), count, channel_seed(seed, j));
    if (shifts.empty()) shifts.assign(std::size_t(count), 0);  // no room: in place (refused at load)
    if (!first_channel) {  // a drawn pairing of strata (Fisher-Yates): the copies differ in the faults' order
      sfd::UniformNoise draw(channel_seed(seed, j) ^ 0x0DDE55EEDull);
      for (std::size_t i = shifts.size(); i > 1; --i)
        std::swap(shifts[i - 1], shifts[std::size_t(draw.unit() * double(i))]);
    }
    first_channel = false;
    per_channel[j] = shifts;
  }
  for (int k = 0; k < count; ++k) {
    std::vector<int> shifts(sc.faults.size(), 0);
    for (std::size_t j = 0; j < sc.faults.size(); ++j) shifts[j] = per_channel[j][std::size_t(k)];
    out.push_back(shifted_channels(sc, shifts, c.samples));
  }
  return out;
}

std::vector<Scenario> single_faults(const Scenario& sc, const std::vector<std::string>& fault_names) {
  std::vector<Scenario> out;
  std::size_t with_faults = 0;
  for (const auto& channel : sc.faults) with_faults += !channel.empty();
  if (with_faults < 2) return out;
  for (std::size_t j = 0; j < sc.faults.size(); ++j) {
    if (sc.faults[j].empty()) continue;
    Scenario one = sc;
    one.name = sc.name + "/" + fault_names[j];
    one.references.clear();
    for (std::size_t i = 0; i < one.faults.size(); ++i)
      if (i != j) one.faults[i].clear();
    out.push_back(std::move(one));
  }
  return out;
}

}  // namespace sfd::app
