#include "sfd_app/summary.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>

#include "sfd/error.hpp"
#include "sfd_app/config.hpp"
#include "sfd_app/csv.hpp"
#include "sfd_app/fingerprint.hpp"

namespace sfd::app {

using nlohmann::json;

namespace {

json number_or_null(double x) { return std::isfinite(x) ? json(x) : json(); }

json index_or_null(bool valid, std::size_t k) { return valid ? json(k) : json(); }

// What a setup fingerprint hashes of a configuration: what it says, not how it is written
// (parsed and written again in one form, keys sorted), without what no run reads.
std::string setup_text(const std::string& contents) {
  json j = json::parse(contents, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) return contents;
  for (const char* unread : {"$schema", "description", "design", "detection", "error_dynamics"}) j.erase(unread);
  return j.dump();
}

}  // namespace

json summary_head(const std::string& tool) { return {{"tool", tool}, {"version", SFD_VERSION}}; }

std::string setup_fingerprint(const Config& c, const std::string& config_text, const std::vector<std::string>& disabled) {
  std::string all = setup_text(config_text) + '\0';
  for (const auto& file : c.files_read()) {
    if (file == c.source) continue;
    std::ifstream in(file, std::ios::binary);
    if (!in) throw sfd::Error(file.string(), "cannot open file");
    all.append(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    all += '\0';
  }
  all += "rms_window " + std::to_string(c.rms_window) + "\nrecovery " + std::to_string(c.recovery) + "\n";
  for (const auto& name : disabled) all += "off " + name + "\n";
  for (const auto& o : c.observers) all += "observer " + o.name + " " + gains_fingerprint(o.gains) + "\n";
  return fingerprint(all);
}

std::string seed_ranges(const std::vector<std::uint64_t>& seeds) {
  std::string s;
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    std::size_t j = i;
    while (j + 1 < seeds.size() && seeds[j + 1] == seeds[j] + 1) ++j;
    s += (s.empty() ? "" : ", ") + std::to_string(seeds[i]) + (j > i ? ".." + std::to_string(seeds[j]) : "");
    i = j;
  }
  return s;
}

json evaluation_record(const ObserverEvaluation& e, const std::vector<std::string>& fault_names) {
  json channels = json::object();
  for (std::size_t j = 0; j < fault_names.size() && j < e.channel_missed.size(); ++j)
    channels[fault_names[j]] = number_or_null(e.channel_missed[j]);
  json events = json::array();
  for (const auto& ev : e.events)
    events.push_back({{"fault", ev.channel < fault_names.size() ? fault_names[ev.channel] : ""},
                      {"channel", ev.channel},
                      {"onset", ev.onset},
                      {"end", ev.end},
                      {"first_alarm", index_or_null(ev.detected, ev.first_alarm)},
                      {"confirmed_alarm", index_or_null(ev.confirmed, ev.confirmed_alarm)},
                      {"masked", ev.masked}});
  return {{"name", e.name},
          {"threshold", e.threshold},
          {"rho", e.spectral_radius},
          {"faulty", e.rates.faulty},
          {"missed", e.rates.missed},
          {"fault_free", e.rates.fault_free},
          {"false_alarms", e.rates.false_alarms},
          {"missed_rate", number_or_null(e.rates.missed_rate())},
          {"false_rate", number_or_null(e.rates.false_rate())},
          {"missed_rate_per_fault", channels},
          {"longest_tail", e.longest_tail},
          {"tail_false_alarms", e.tail_false_alarms},
          {"fault_tail", e.fault_tail},
          {"fault_tail_false_alarms", e.fault_tail_false_alarms},
          {"events", events}};
}

json alarm_events_record(const AlarmEventSummary& e) {
  json listed = json::array();
  for (const auto& ev : e.confirmed)
    listed.push_back({{"start", ev.start},
                      {"confirmed_at", ev.confirmed_at},
                      {"cleared_at", index_or_null(ev.cleared, ev.cleared_at)},
                      {"peak", ev.peak}});
  return {{"evaluated", e.evaluated},
          {"alarm_samples", e.alarm_samples},
          {"events", e.events},
          {"confirmed_events", e.confirmed_events},
          {"confirmed", listed},
          {"listed_at_most", AlarmEventSummary::listed}};
}

namespace {

/// A count or a sample index of a record: a whole number >= 0 (JSON's -1 is
/// no std::size_t, and must not wrap to 2^64 - 1) and, where `below` is given, < below.
std::size_t whole_number(const json& j, const char* key, const std::string& where, std::size_t below = 0) {
  const json& v = j.at(key);
  if (!v.is_number_unsigned())
    throw sfd::Error(where, std::string(key) + ": must be a whole number >= 0, got " + v.dump());
  const auto n = v.get<std::size_t>();
  if (below > 0 && n >= below)
    throw sfd::Error(where, std::string(key) + ": " + std::to_string(n) + " lies outside the run of " +
                                std::to_string(below) + " samples");
  return n;
}

}  // namespace

ObserverEvaluation evaluation_from_record(const json& j, const std::string& where, std::size_t samples) {
  ObserverEvaluation e;
  try {
    e.name = j.at("name").get<std::string>();
    check_name(e.name, where + ": observer name");
    e.threshold = j.at("threshold").get<double>();
    if (!(e.threshold >= 0)) throw sfd::Error(where, "threshold: must be >= 0, got " + j.at("threshold").dump());
    e.rates.faulty = whole_number(j, "faulty", where);
    e.rates.missed = whole_number(j, "missed", where);
    e.rates.fault_free = whole_number(j, "fault_free", where);
    e.rates.false_alarms = whole_number(j, "false_alarms", where);
    if (e.rates.missed > e.rates.faulty || e.rates.false_alarms > e.rates.fault_free)
      throw sfd::Error(where, "more missed or false alarms than samples");
    if (samples > 0 && e.rates.faulty + e.rates.fault_free > samples)
      throw sfd::Error(where, "more evaluated samples than the run's " + std::to_string(samples));
    if (j.contains("longest_tail")) {  // records before tails were counted have none
      e.longest_tail = whole_number(j, "longest_tail", where, samples > 0 ? samples + 1 : 0);  // at most the run
      e.tail_false_alarms = whole_number(j, "tail_false_alarms", where);
      if (e.tail_false_alarms > e.rates.false_alarms) throw sfd::Error(where, "more false alarms in tails than in all");
    }
    if (j.contains("fault_tail")) {  // records before it have none
      e.fault_tail = whole_number(j, "fault_tail", where);
      e.fault_tail_false_alarms = whole_number(j, "fault_tail_false_alarms", where);
      if (e.fault_tail_false_alarms > e.rates.false_alarms)
        throw sfd::Error(where, "more false alarms in fault tails than in all");
    }
    for (const auto& r : j.at("events")) {
      FaultEvent ev;
      ev.channel = whole_number(r, "channel", where);
      ev.onset = whole_number(r, "onset", where, samples);
      ev.end = whole_number(r, "end", where, samples);
      if (ev.end < ev.onset) throw sfd::Error(where, "a fault event that ends before its onset");
      const json& first = r.at("first_alarm");
      const json& confirmed = r.at("confirmed_alarm");
      if ((ev.detected = !first.is_null())) ev.first_alarm = whole_number(r, "first_alarm", where, samples);
      if ((ev.confirmed = !confirmed.is_null())) ev.confirmed_alarm = whole_number(r, "confirmed_alarm", where, samples);
      ev.masked = r.contains("masked") && r.at("masked").get<bool>();  // records before masking had none
      if (ev.masked && (ev.detected || ev.confirmed)) throw sfd::Error(where, "a masked event with an alarm of its own");
      if ((ev.detected && ev.first_alarm < ev.onset) || (ev.confirmed && ev.confirmed_alarm < ev.onset))
        throw sfd::Error(where, "an alarm before its fault's onset");
      e.events.push_back(ev);
    }
  } catch (const json::exception& x) {
    throw sfd::Error(where, "not a run record of sfd-simulate (" + printable(x.what()) + ")");
  }
  return e;
}

json references_record(const std::vector<ReferenceRates>& references) {
  json out = json::array();
  for (const auto& ref : references)
    out.push_back({{"label", ref.label}, {"missed_percent", ref.missed}, {"false_percent", ref.false_alarms}});
  return out;
}

json stats_record(const Stats& s) {
  return {{"mean", number_or_null(s.mean)},
          {"min", number_or_null(s.min)},
          {"max", number_or_null(s.max)},
          {"p95", number_or_null(s.p95)},
          {"count", s.count}};
}

json observer_stats_record(const ObserverStats& s) {
  json events = json::array();
  for (std::size_t e = 0; e < s.events.size(); ++e)
    events.push_back({{"event", s.events[e]},
                      {"delay", stats_record(s.delay[e])},
                      {"confirmed_delay", stats_record(s.confirmed[e])},
                      {"runs_without_alarm", s.undetected[e]},
                      {"runs_without_confirmation", s.unconfirmed[e]},
                      {"runs_masked", s.masked[e]}});
  return {{"name", s.name},
          {"missed_percent", stats_record(s.missed)},
          {"false_percent", stats_record(s.false_alarms)},
          {"longest_tail", stats_record(s.tail)},
          {"tail_false_alarms", s.tail_false_alarms},
          {"fault_tail", s.fault_tail},
          {"fault_tail_false_alarms", s.fault_tail_false_alarms},
          {"false_alarms", s.false_alarm_count},
          {"events", events}};
}

nlohmann::json random_onsets_record(const std::vector<RandomOnsetEvaluation>& ev) {
  nlohmann::json t = nlohmann::json::array();
  for (const auto& e : ev) {
    nlohmann::json obs = nlohmann::json::array();
    for (const auto& ob : e.observers)
      obs.push_back({{"name", ob.name},
                     {"missed_percent", stats_record(ob.missed_stats)},
                     {"false_percent", stats_record(ob.false_stats)}});
    t.push_back({{"scenario", e.scenario.name}, {"observers", obs}});
  }
  return t;
}

MonteCarloSummaryWriter::MonteCarloSummaryWriter(const std::filesystem::path& path, json head) : out_(path) {
  if (!head.contains("mode")) head["mode"] = "monte_carlo";
  std::string text = head.dump();
  text.pop_back();  // the closing brace: the scenarios follow
  put(text + ",\n\"scenarios\": [");
}

void MonteCarloSummaryWriter::put(const std::string& text) {
  if (std::fwrite(text.data(), 1, text.size(), out_.stream()) != text.size())
    throw sfd::Error("--summary-json", "write failed");
}

void MonteCarloSummaryWriter::begin_scenario(const MonteCarloSetup& s) {
  fault_names_ = s.fault_names;
  const json head = {{"scenario", s.scenario},
                     {"fault_names", s.fault_names},
                     {"setup_fingerprint", s.setup_fingerprint},
                     {"consecutive", s.consecutive},
                     {"random_phases", s.random_phases},
                     {"samples", s.samples}};
  std::string text = head.dump();
  text.pop_back();
  put(std::string(first_scenario_ ? "\n" : ",\n") + text + ",\n\"runs\": [");
  first_scenario_ = false;
  first_run_ = true;
}

void MonteCarloSummaryWriter::add_run(const RunRecord& run) {
  json observers = json::array();
  for (const auto& o : run.observers) observers.push_back(evaluation_record(o, fault_names_));
  put(std::string(first_run_ ? "\n" : ",\n") + json{{"seed", run.seed}, {"observers", observers}}.dump());
  first_run_ = false;
}

void MonteCarloSummaryWriter::end_scenario(const std::vector<ObserverStats>& stats) {
  json s = json::array();
  for (const auto& o : stats) s.push_back(observer_stats_record(o));
  put("\n],\n\"statistics\": " + s.dump() + "}");
}

void MonteCarloSummaryWriter::finish() {
  put("\n]}\n");
  out_.commit();
}

std::vector<MergedScenario> merge_monte_carlo(const std::vector<std::filesystem::path>& files) {
  std::vector<MergedScenario> merged;
  std::vector<std::map<std::uint64_t, std::size_t>> seeds_of;  // per merged scenario: seed → its file
  for (std::size_t f = 0; f < files.size(); ++f) {
    const auto& file = files[f];
    const std::string where = file.string();
    std::error_code ec;
    if (std::filesystem::is_directory(file, ec)) throw sfd::Error(where, "is a folder: give the summary files in it");
    std::ifstream in(file, std::ios::binary);
    if (!in) throw sfd::Error(where, "cannot open file");
    // The callback folds each run as soon as it is parsed and drops it.
    std::string key3;  // the latest key inside a scenario object
    MonteCarloSetup setup;
    constexpr std::size_t none = std::size_t(-1);
    std::size_t target = none;  // index in merged
    std::size_t scenario_count = 0;
    json setup_fields = json::object();
    auto setup_ready = [&] {
      if (target != none) return;
      try {
        setup.scenario = setup_fields.at("scenario").get<std::string>();
        setup.fault_names = setup_fields.at("fault_names").get<std::vector<std::string>>();
        setup.setup_fingerprint = setup_fields.at("setup_fingerprint").get<std::string>();
        setup.consecutive = setup_fields.at("consecutive").get<std::size_t>();
        setup.random_phases = setup_fields.at("random_phases").get<bool>();
        if (setup_fields.contains("samples")) setup.samples = whole_number(setup_fields, "samples", where);
      } catch (const json::exception& x) {
        throw sfd::Error(where, "scenario " + std::to_string(scenario_count) +
                                    ": not a Monte Carlo summary of sfd-simulate (" + printable(x.what()) + ")");
      }
      // Names become terminal text and file names: the configuration's rules hold for them here too.
      check_name(setup.scenario, where + ": scenario " + std::to_string(scenario_count) + ": name");
      for (const auto& name : setup.fault_names) check_name(name, where + ": scenario " + setup.scenario + ": fault name");
      for (std::size_t i = 0; i < merged.size(); ++i)
        if (merged[i].setup.scenario == setup.scenario) target = i;
      if (target == none) {
        target = merged.size();
        merged.push_back({});
        merged.back().setup = setup;
        merged.back().summary = MonteCarloSummary(setup.fault_names);
        seeds_of.emplace_back();
      }
      auto& m = merged[target];
      const auto& s = m.setup;
      if (s.setup_fingerprint != setup.setup_fingerprint || s.fault_names != setup.fault_names ||
          s.consecutive != setup.consecutive || s.random_phases != setup.random_phases || s.samples != setup.samples)
        throw sfd::Error(where, "scenario " + setup.scenario + " was run with another setup than in " +
                                    m.files.front() + " (configuration, gains, --off, --rms-window, "
                                    "--consecutive or --random-phases differ): such runs do not merge");
      if (m.files.empty() || m.files.back() != where) m.files.push_back(where);
    };
    json root;
    try {
      root = json::parse(in, [&](int depth, json::parse_event_t event, json& parsed) {
        if (depth > 16) throw sfd::Error(where, "nested deeper than a Monte Carlo summary is");
        if (depth == 2 && event == json::parse_event_t::object_start) {
          ++scenario_count;
          target = none;
          setup_fields = json::object();
          key3.clear();
        }
        if (depth == 3 && event == json::parse_event_t::key) key3 = parsed.get<std::string>();
        if (depth == 3 && event == json::parse_event_t::value && key3 != "runs" && key3 != "statistics")
          setup_fields[key3] = parsed;
        if (depth == 3 && event == json::parse_event_t::array_end && key3 == "fault_names") setup_fields[key3] = parsed;
        if (depth == 4 && event == json::parse_event_t::object_end && key3 == "runs") {
          setup_ready();
          RunRecord run;
          try {
            if (!parsed.at("seed").is_number_unsigned())
              throw sfd::Error(where, "scenario " + setup.scenario + ": seed: must be a whole number >= 0, got " +
                                          parsed.at("seed").dump());
            run.seed = parsed.at("seed").get<std::uint64_t>();
            std::size_t i = 0;
            for (const auto& o : parsed.at("observers")) {
              const std::string at = where + ": scenario " + setup.scenario + ", seed " + std::to_string(run.seed) +
                                     ", observer " + std::to_string(i++);
              run.observers.push_back(evaluation_from_record(o, at, setup.samples));
              for (const auto& ev : run.observers.back().events)
                if (ev.channel >= setup.fault_names.size())
                  throw sfd::Error(at, "a fault event on channel " + std::to_string(ev.channel) + " of " +
                                           std::to_string(setup.fault_names.size()));
            }
          } catch (const json::exception& x) {
            throw sfd::Error(where, "scenario " + setup.scenario + ": a run that is no run record (" + printable(x.what()) + ")");
          }
          const auto [it, fresh] = seeds_of[target].emplace(run.seed, f);
          if (!fresh)
            throw sfd::Error(where, "scenario " + setup.scenario + ": seed " + std::to_string(run.seed) + " is also in " +
                                        (it->second == f ? std::string("this file") : files[it->second].string()) +
                                        ": a merge counts each run once, so shards need disjoint seeds");
          merged[target].summary.add(run);
          return false;  // folded: not kept
        }
        return true;
      });
    } catch (const json::exception& x) {
      throw sfd::Error(where, "malformed JSON: " + printable(x.what()));
    }
    if (root.is_object() && root.value("mode", "") == "monte_carlo_merged")
      throw sfd::Error(where, "is a merged summary, which keeps the statistics but not the runs: merge the shards "
                              "themselves");
    const std::string tool = root.is_object() ? root.value("tool", "") : "";  // "" fails the test below
    if ((tool != "sfd-simulate" && tool != "sfd-python") || root.value("mode", "") != "monte_carlo")
      throw sfd::Error(where, "not a Monte Carlo summary of sfd-simulate (written by --monte-carlo N --summary-json) "
                              "or of sfd.monte_carlo in Python");
  }
  for (std::size_t i = 0; i < merged.size(); ++i)
    for (const auto& [seed, file] : seeds_of[i]) merged[i].seeds.push_back(seed);
  if (merged.empty()) throw sfd::Error("--merge", "the summaries hold no runs");
  return merged;
}

}  // namespace sfd::app
