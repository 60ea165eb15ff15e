#pragma once
/// \file summary.hpp
/// What --summary-json writes: the figures a tool prints, as JSON. Monte Carlo
/// summaries carry every run's record (counts and events), written as the runs
/// finish, so that summaries of disjoint seed ranges merge into exactly the
/// figures of one run over all of them (merge_monte_carlo).

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sfd_app/monte_carlo.hpp"
#include "sfd_app/output_file.hpp"
#include "sfd_app/simulation.hpp"

namespace sfd::app {

/// {"tool", "version"}: the head of every summary.
nlohmann::json summary_head(const std::string& tool);

/// Of what a Monte Carlo run of `c` depends on, so that shards of one setup merge however
/// their files were written or named: the configuration (`config_text`, by setup_text), its
/// CSV signals' data, every observer's name and gains (from the file itself, a gains_file or
/// --observer alike), the evaluation options and the disturbances switched off.
/// Throws sfd::Error for a CSV signal it cannot read.
std::string setup_fingerprint(const Config& c, const std::string& config_text, const std::vector<std::string>& disabled);

/// "1..5, 9": seeds with runs of consecutive ones contracted.
std::string seed_ranges(const std::vector<std::uint64_t>& seeds);

/// Counts, rates, per-fault missed rates and events of one observer; a rate
/// with an empty denominator is null.
nlohmann::json evaluation_record(const ObserverEvaluation& e, const std::vector<std::string>& fault_names);
/// The alarm events of a run without ground truth (the first confirmed ones listed).
nlohmann::json alarm_events_record(const AlarmEventSummary& e);
/// The inverse of evaluation_record for what Monte Carlo statistics need
/// (name, threshold, counts, events). Throws sfd::Error naming `where` for a
/// record that could not be the tools': a count that is no whole number >= 0,
/// more missed or false alarms than samples, a sample index outside a run of
/// `samples` (0: not known, not checked), a name outside the configuration's rules.
ObserverEvaluation evaluation_from_record(const nlohmann::json& j, const std::string& where, std::size_t samples = 0);

/// A scenario's published reference rates: [{"label", "missed_percent", "false_percent"}].
nlohmann::json references_record(const std::vector<ReferenceRates>& references);

/// {"mean", "min", "max", "p95", "count"}; NaN as null.
nlohmann::json stats_record(const Stats& s);
nlohmann::json observer_stats_record(const ObserverStats& s);
/// A random-onset table (monte_carlo.hpp's random_onsets), per scenario and observer.
nlohmann::json random_onsets_record(const std::vector<RandomOnsetEvaluation>& table);

/// What a set of Monte Carlo runs depends on besides its seeds; runs merge only
/// when these agree.
struct MonteCarloSetup {
  std::string scenario;
  std::vector<std::string> fault_names;
  std::string setup_fingerprint;  ///< of the configuration, gains files and options that change a run
  std::size_t consecutive = 5;
  bool random_phases = false;
  std::size_t samples = 0;  ///< the run's length; 0 in shards written before it was recorded
};

/// A Monte Carlo summary written as it runs: begin_scenario, then every run,
/// then end_scenario with the statistics; finish commits the file.
class MonteCarloSummaryWriter {
 public:
  MonteCarloSummaryWriter(const std::filesystem::path& path, nlohmann::json head);
  void begin_scenario(const MonteCarloSetup& setup);
  void add_run(const RunRecord& run);
  void end_scenario(const std::vector<ObserverStats>& stats);
  void finish();

 private:
  void put(const std::string& text);
  OutputFile out_;
  std::vector<std::string> fault_names_;
  bool first_scenario_ = true, first_run_ = true;
};

/// One scenario's runs gathered from several summaries.
struct MergedScenario {
  MonteCarloSetup setup;
  std::vector<std::uint64_t> seeds;  ///< sorted
  MonteCarloSummary summary{{}};
  std::vector<std::string> files;    ///< the summaries it came from
};

/// Reads Monte Carlo summaries of sfd-simulate (streaming: the runs are folded
/// as they are read, never held) and merges each scenario's runs. Throws
/// sfd::Error for a file that is no such summary, setups that differ for one
/// scenario, or a seed in two files.
std::vector<MergedScenario> merge_monte_carlo(const std::vector<std::filesystem::path>& files);

}  // namespace sfd::app
