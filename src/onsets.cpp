#include "sfd_app/onsets.hpp"

#include <algorithm>
#include <climits>

#include "sfd/error.hpp"
#include "sfd/noise.hpp"

namespace sfd::app {

ShiftRange onset_shifts(const Scenario& sc, const Config& c) {
  int first = INT_MAX, last = INT_MIN;
  for (const auto& channel : sc.faults)
    for (const auto& seg : channel) first = std::min(first, seg.from), last = std::max(last, seg.to);
  if (first == INT_MAX) return {};
  const int low = sc.onsets ? (*sc.onsets)[0] : c.transient;
  const int high = std::min(sc.onsets ? (*sc.onsets)[1] : c.samples - 1, c.samples - 1 - (last - first));
  return {low - first, high - first};
}

Scenario shifted(const Scenario& sc, int shift, int samples) {
  Scenario out = sc;
  out.name = sc.name + (shift < 0 ? "" : "+") + std::to_string(shift);
  out.references.clear();
  for (auto& channel : out.faults) {
    std::vector<FaultSegment> kept;
    for (auto seg : channel) {
      seg.from += shift;
      seg.to = std::min(seg.to + shift, samples - 1);
      if (seg.from < samples && seg.to >= 0) kept.push_back(seg);
    }
    channel = kept;
  }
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
