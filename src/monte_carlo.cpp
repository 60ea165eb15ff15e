#include "sfd_app/monte_carlo.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <limits>
#include <mutex>
#include <functional>

#include "sfd/error.hpp"
#include "sfd/parallel_for.hpp"
#include "sfd_app/onsets.hpp"

namespace sfd::app {

Stats stats(std::vector<double> v) {
  ValueCounts counts;
  for (double x : v) counts.add(x);
  return counts.stats();
}

void ValueCounts::add(double value) {
  if (!std::isnan(value)) ++counts_[value];
}

Stats ValueCounts::stats() const {
  Stats s;
  for (const auto& [value, count] : counts_) s.count += count;
  if (s.count == 0) {
    s.mean = s.min = s.max = s.p95 = std::numeric_limits<double>::quiet_NaN();
    return s;
  }
  // One addition per value, in value order: the sum a sorted list would give.
  double sum = 0;
  const std::size_t rank = std::max<std::size_t>(std::size_t(std::ceil(0.95 * double(s.count))), 1);  // nearest rank
  std::size_t seen = 0;
  for (const auto& [value, count] : counts_) {
    for (std::size_t i = 0; i < count; ++i) sum += value;
    if (seen < rank && seen + count >= rank) s.p95 = value;
    seen += count;
  }
  s.mean = sum / double(s.count);
  s.min = counts_.begin()->first;
  s.max = counts_.rbegin()->first;
  return s;
}

void MonteCarloSummary::add(const RunRecord& run) {
  if (observers_.empty()) {
    for (const auto& ob : run.observers) {
      PerObserver p;
      p.name = ob.name;
      for (const auto& e : ob.events) p.events.emplace_back(e.channel, e.onset);
      p.delay.resize(p.events.size());
      p.confirmed.resize(p.events.size());
      p.undetected.assign(p.events.size(), 0);
      p.unconfirmed.assign(p.events.size(), 0);
      p.masked.assign(p.events.size(), 0);
      observers_.push_back(std::move(p));
    }
  }
  const std::string seed = "run with seed " + std::to_string(run.seed);
  if (run.observers.size() != observers_.size())
    throw sfd::Error(seed, "has " + std::to_string(run.observers.size()) + " observer(s), the first run " +
                               std::to_string(observers_.size()));
  for (std::size_t j = 0; j < observers_.size(); ++j) {
    auto& p = observers_[j];
    const auto& ob = run.observers[j];
    if (ob.name != p.name) throw sfd::Error(seed, "has observer '" + ob.name + "' where the first run has '" + p.name + "'");
    if (ob.events.size() != p.events.size())
      throw sfd::Error(seed, "observer '" + ob.name + "' has " + std::to_string(ob.events.size()) +
                                 " fault event(s), the first run " + std::to_string(p.events.size()));
    p.tail.add(double(ob.longest_tail));
    p.tail_false_alarms += ob.tail_false_alarms;
    p.fault_tail = std::max(p.fault_tail, ob.fault_tail);
    p.fault_tail_false_alarms += ob.fault_tail_false_alarms;
    p.false_alarms_counted += ob.rates.false_alarms;
    p.missed.add(100 * ob.rates.missed_rate());
    p.false_alarms.add(100 * ob.rates.false_rate());
    for (std::size_t e = 0; e < p.events.size(); ++e) {
      const auto& ev = ob.events[e];
      if (ev.channel != p.events[e].first || ev.onset != p.events[e].second)
        throw sfd::Error(seed, "has a fault event at sample " + std::to_string(ev.onset) +
                                   " where the first run has one at " + std::to_string(p.events[e].second));
      if (ev.masked) {  // neither detected nor missed: no delay to count
        ++p.masked[e];
        continue;
      }
      if (ev.detected) p.delay[e].add(double(ev.delay()));
      else ++p.undetected[e];
      if (ev.confirmed) p.confirmed[e].add(double(ev.confirmed_delay()));
      else ++p.unconfirmed[e];
    }
  }
  ++runs_;
}

std::vector<ObserverStats> MonteCarloSummary::stats() const {
  std::vector<ObserverStats> out;
  for (const auto& p : observers_) {
    ObserverStats s;
    s.name = p.name;
    s.missed = p.missed.stats();
    s.false_alarms = p.false_alarms.stats();
    for (const auto& [channel, onset] : p.events)
      s.events.push_back((channel < fault_names_.size() ? fault_names_[channel] : "f" + std::to_string(channel)) + "@" +
                         std::to_string(onset));
    for (std::size_t e = 0; e < p.events.size(); ++e) {
      s.delay.push_back(p.delay[e].stats());
      s.confirmed.push_back(p.confirmed[e].stats());
    }
    s.undetected = p.undetected;
    s.unconfirmed = p.unconfirmed;
    s.masked = p.masked;
    s.tail = p.tail.stats();
    s.tail_false_alarms = p.tail_false_alarms;
    s.fault_tail = p.fault_tail;
    s.fault_tail_false_alarms = p.fault_tail_false_alarms;
    s.false_alarm_count = p.false_alarms_counted;
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<ObserverStats> monte_carlo(const Config& config, const Scenario& sc, const MonteCarloOptions& o) {
  const std::size_t runs = o.seeds.size();
  if (runs == 0) detail::raise("monte_carlo", "needs at least one seed");
  const unsigned threads = unsigned(std::min<std::size_t>(thread_count(o.threads), runs));
  // Records finish out of order; they are folded in seed order, and a task
  // waits rather than run more than `window` seeds ahead of the oldest one
  // still missing, so the records held at any time stay few.
  const std::size_t window = 16 * std::size_t(threads);
  MonteCarloSummary summary(config.fault_names);
  std::map<std::size_t, RunRecord> finished;
  std::size_t folded = 0;
  bool failed = false;  // a failed run is never folded: the waiting tasks must not wait for it
  std::mutex mutex;
  std::condition_variable room;
  std::atomic<std::size_t> done{0};
  const auto fault = fault_residuals(config, sc);  // the same for every seed

  auto run = [&](std::size_t i) {
    try {
      {
        std::unique_lock<std::mutex> lock(mutex);
        room.wait(lock, [&] { return i < folded + window || failed; });
        if (failed) return;
      }
      if (o.stop && o.stop->load()) throw sfd::Error("monte_carlo", "interrupted");
      Config c = config;
      if (o.random_phases) draw_disturbance_phases(c, o.seeds[i]);
      const auto result = simulate(c, sc, o.seeds[i], o.consecutive, &fault);
      RunRecord record;
      record.seed = o.seeds[i];
      record.observers.assign(result.observers.begin(), result.observers.end());  // counts and events only
      std::unique_lock<std::mutex> lock(mutex);
      finished.emplace(i, std::move(record));
      for (auto it = finished.begin(); it != finished.end() && it->first == folded; it = finished.erase(it), ++folded) {
        summary.add(it->second);
        if (o.on_run) o.on_run(it->second);
      }
      room.notify_all();
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex);
      failed = true;
      room.notify_all();
      throw;
    }
    ++done;
  };
  int tick = 0;
  std::function<void()> poll;  // the calling thread reports progress while the pool works
  if (o.progress)
    poll = [&] {
      if (tick++ % 20 == 0) o.progress(done, runs);
    };
  parallel_for(runs, threads, run, poll);
  if (o.progress) o.progress(done, runs);
  return summary.stats();
}

std::vector<OnsetStats> random_onsets(const Config& config, const Scenario& sc, int sets, const MonteCarloOptions& o) {
  if (sets < 1) detail::raise("onset_sets", "must be >= 1, got ", sets);
  std::vector<OnsetStats> out;
  MonteCarloOptions each = o;
  each.random_phases = false;
  each.progress = nullptr;
  for (int i = 0; i < sets; ++i) {
    const std::uint64_t seed = first_random_onset_seed + std::uint64_t(i);
    Config c = config;
    draw_disturbance_phases(c, seed);
    const Scenario moved = drawn_onsets(sc, config, seed);
    const auto st = monte_carlo(c, moved, each);
    if (out.empty())
      for (const auto& ob : st) out.push_back({ob.name, {}, {}, {}, {}});
    for (std::size_t j = 0; j < st.size(); ++j) {
      out[j].missed.push_back(st[j].missed.mean);
      out[j].false_alarms.push_back(st[j].false_alarms.mean);
    }
    if (o.progress) o.progress(std::size_t(i + 1) * o.seeds.size(), std::size_t(sets) * o.seeds.size());
  }
  for (auto& ob : out) {
    ob.missed_stats = stats(ob.missed);
    ob.false_stats = stats(ob.false_alarms);
  }
  return out;
}

}  // namespace sfd::app
