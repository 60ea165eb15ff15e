// Any bytes as a Monte Carlo summary to merge (sfd-simulate --merge, Python's
// merge_monte_carlo), alone and beside a real shard: the reader must return or
// throw sfd::Error, and whatever it merges must be a possible run of what it
// claims: rates in [0, 100], delays inside the run, counts no larger than the
// runs, names without control bytes. Anything else aborts.
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "sfd/error.hpp"
#include "sfd_app/summary.hpp"

namespace {

void require(bool ok) {
  if (!ok) std::abort();
}

void require_printable(const std::string& s) {
  for (char ch : s) require(static_cast<unsigned char>(ch) >= 0x20 && ch != 0x7f);
}

void require_within(const sfd::app::Stats& s, double low, double high, std::size_t runs) {
  require(s.count <= runs);
  if (s.count == 0) return;
  for (double v : {s.mean, s.min, s.max, s.p95}) require(v >= low && v <= high);
  require(s.min <= s.mean && s.mean <= s.max && s.p95 <= s.max);
}

void check(const std::vector<sfd::app::MergedScenario>& merged) {
  for (const auto& m : merged) {
    require_printable(m.setup.scenario);
    for (const auto& f : m.setup.fault_names) require_printable(f);
    const std::size_t runs = m.summary.runs();
    require(runs == m.seeds.size());
    const double samples = m.setup.samples ? double(m.setup.samples) : 1e300;
    for (const auto& o : m.summary.stats()) {
      require_printable(o.name);
      require_within(o.missed, 0, 100, runs);
      require_within(o.false_alarms, 0, 100, runs);
      for (std::size_t e = 0; e < o.events.size(); ++e) {
        require_printable(o.events[e]);
        require_within(o.delay[e], 0, samples, runs);
        require_within(o.confirmed[e], 0, samples, runs);
        require(o.undetected[e] <= runs && o.unconfirmed[e] <= runs && o.masked[e] <= runs);
      }
      require(o.tail_false_alarms <= o.false_alarm_count);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path file =
      std::filesystem::temp_directory_path() / ("sfd_fuzz_shard_" + std::to_string(::getpid()) + ".json");
  std::ofstream(file, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data), std::streamsize(size));
  try {
    check(sfd::app::merge_monte_carlo({file}));
  } catch (const sfd::Error& e) {
    require_printable(e.what());
  }
  try {  // beside a real shard of the paper's example (seeds 1-2)
    check(sfd::app::merge_monte_carlo({SFD_SHARD_JSON, file}));
  } catch (const sfd::Error& e) {
    require_printable(e.what());
  }
  return 0;
}
