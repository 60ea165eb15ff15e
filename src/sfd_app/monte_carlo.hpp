#pragma once
/// \file monte_carlo.hpp
/// Alarm rates and delays over many noise seeds, run in parallel. Each seed's
/// run is independent and stored at its own index, so the statistics are the
/// same whatever the number of threads.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "sfd_app/config.hpp"

namespace sfd::app {

/// mean, min, max and 95th percentile (nearest rank) of a sample; NaN if empty.
struct Stats {
  double mean = 0, min = 0, max = 0, p95 = 0;
  std::size_t count = 0;
};
Stats stats(std::vector<double> values);

struct MonteCarloOptions {
  std::vector<std::uint64_t> seeds;
  bool random_phases = false;  ///< also draw every sine disturbance's phase per run (from the seed)
  unsigned threads = 0;        ///< 0: all cores
  std::size_t consecutive = 5;
  std::function<void(std::size_t done, std::size_t total)> progress;  ///< called from the calling thread
};

struct ObserverStats {
  std::string name;
  Stats missed, false_alarms;            ///< percent
  std::vector<std::string> events;       ///< "f_act@400", …
  std::vector<Stats> delay, confirmed;   ///< samples, over the runs that detected the event
  std::vector<std::size_t> undetected;   ///< runs without any alarm in the event / without confirmation
  std::vector<std::size_t> unconfirmed;
};

/// Runs `scenario` once per seed and summarises every observer.
std::vector<ObserverStats> monte_carlo(const Config& config, const Scenario& scenario, const MonteCarloOptions& options);

}  // namespace sfd::app
