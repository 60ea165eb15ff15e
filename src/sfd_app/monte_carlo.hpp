#pragma once
/// \file monte_carlo.hpp
/// Alarm rates and delays over many noise seeds, run in parallel. Each run
/// leaves a small record (its counts and events), folded into value counts as
/// it arrives: memory does not grow with the number of runs, the statistics do
/// not depend on the thread count, and the records of runs over disjoint seed
/// ranges merge into exactly the statistics of one run over all of them.

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "sfd_app/config.hpp"
#include "sfd_app/simulation.hpp"

namespace sfd::app {

/// mean, min, max and 95th percentile (nearest rank) of a sample; NaN if empty.
struct Stats {
  double mean = 0, min = 0, max = 0, p95 = 0;
  std::size_t count = 0;
};
Stats stats(std::vector<double> values);

/// A sample kept as value → count. A rate over a fixed number of samples or a
/// delay in samples takes at most samples + 1 distinct values, so the memory is
/// bounded by the run length, not by the number of values added. The order
/// statistics are exact. The mean sums in value order, so any grouping of the
/// same values (threads, shards) gives the same bits. NaN values are not added.
class ValueCounts {
 public:
  void add(double value);
  Stats stats() const;
  std::size_t distinct() const { return counts_.size(); }

 private:
  std::map<double, std::size_t> counts_;
};

/// One Monte Carlo run: its seed and the evaluation of every observer.
struct RunRecord {
  std::uint64_t seed = 0;
  std::vector<ObserverEvaluation> observers;
};

struct ObserverStats {
  std::string name;
  Stats missed, false_alarms;            ///< percent
  std::vector<std::string> events;       ///< "f_act@400", …
  std::vector<Stats> delay, confirmed;   ///< samples, over the runs that detected the event
  std::vector<std::size_t> undetected;   ///< runs without any alarm in the event / without confirmation
  std::vector<std::size_t> unconfirmed;
  std::vector<std::size_t> masked;       ///< runs whose alarm was on from before the onset through the event
  Stats tail;                            ///< longest tail per run (ObserverEvaluation::longest_tail) [samples]
  std::size_t tail_false_alarms = 0, false_alarm_count = 0;  ///< false alarms inside tails, and in all, over the runs
  std::size_t fault_tail = 0;  ///< the longest ObserverEvaluation::fault_tail of the runs [samples]
  std::size_t fault_tail_false_alarms = 0;  ///< false alarms inside the fault tails, over the runs
};

/// The statistics of a set of runs, built one record at a time.
class MonteCarloSummary {
 public:
  explicit MonteCarloSummary(std::vector<std::string> fault_names) : fault_names_(std::move(fault_names)) {}
  /// Throws sfd::Error if the record's observers or fault events differ from
  /// the first record's (runs of another scenario or configuration).
  void add(const RunRecord& run);
  std::size_t runs() const { return runs_; }
  std::vector<ObserverStats> stats() const;

 private:
  struct PerObserver {
    std::string name;
    ValueCounts missed, false_alarms;
    std::vector<std::pair<std::size_t, std::size_t>> events;  // (channel, onset)
    std::vector<ValueCounts> delay, confirmed;
    std::vector<std::size_t> undetected, unconfirmed, masked;
    ValueCounts tail;
    std::size_t tail_false_alarms = 0, false_alarms_counted = 0, fault_tail = 0, fault_tail_false_alarms = 0;
  };
  std::vector<std::string> fault_names_;
  std::vector<PerObserver> observers_;
  std::size_t runs_ = 0;
};

struct MonteCarloOptions {
  std::vector<std::uint64_t> seeds;
  bool random_phases = false;  ///< also draw every sine disturbance's phase per run (from the seed)
  unsigned threads = 0;        ///< 0: all cores
  std::size_t consecutive = 5;
  std::function<void(std::size_t done, std::size_t total)> progress;  ///< called from the calling thread
  /// Called with every run's record, in the order of `seeds`, one call at a time.
  std::function<void(const RunRecord&)> on_run;
  /// Raised by the caller: no further run starts and monte_carlo throws sfd::Error("monte_carlo", "interrupted").
  const std::atomic<bool>* stop = nullptr;
};

/// Runs `scenario` once per seed and summarises every observer.
std::vector<ObserverStats> monte_carlo(const Config& config, const Scenario& scenario, const MonteCarloOptions& options);

/// Random onset sets draw their disturbance phases and onsets from seeds 3001, 3002, …
inline constexpr std::uint64_t first_random_onset_seed = 3001;

/// An observer's rates at random fault onsets: each onset set's mean over the
/// seeds, and their statistics over the sets [percent].
struct OnsetStats {
  std::string name;
  std::vector<double> missed, false_alarms;  ///< per onset set (NaN: no sample to count)
  Stats missed_stats, false_stats;
};

/// A scenario at random fault onsets: every observer's rates over the onset sets.
struct RandomOnsetEvaluation {
  Scenario scenario;
  std::vector<OnsetStats> observers;  ///< in the configuration's observer order
};

/// The scenario run at every seed of `options` in `sets` onset sets: in set i
/// its faults at onsets drawn from their range as its onset_draw says
/// (drawn_onsets, onsets.hpp) and
/// every sine disturbance at a drawn phase, both from seed
/// first_random_onset_seed + i. A scenario without faults runs with drawn
/// phases only. `options.random_phases` is not used (the set draws them).
std::vector<OnsetStats> random_onsets(const Config& config, const Scenario& scenario, int sets,
                                      const MonteCarloOptions& options);

}  // namespace sfd::app
