#include "sfd_app/monte_carlo.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <mutex>
#include <thread>

#include "sfd/noise.hpp"
#include "sfd_app/simulation.hpp"

namespace sfd::app {

Stats stats(std::vector<double> v) {
  Stats s;
  s.count = v.size();
  if (v.empty()) {
    s.mean = s.min = s.max = s.p95 = std::numeric_limits<double>::quiet_NaN();
    return s;
  }
  std::sort(v.begin(), v.end());
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / double(v.size());
  s.min = v.front();
  s.max = v.back();
  const std::size_t rank = std::size_t(std::ceil(0.95 * double(v.size())));  // nearest rank, 1-based
  s.p95 = v[std::max<std::size_t>(rank, 1) - 1];
  return s;
}

std::vector<ObserverStats> monte_carlo(const Config& config, const Scenario& sc, const MonteCarloOptions& o) {
  const std::size_t runs = o.seeds.size();
  if (runs == 0) detail::raise("monte_carlo", "needs at least one seed");
  std::vector<SimulationRun> results(runs);
  std::atomic<std::size_t> next{0}, done{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto worker = [&] {
    for (std::size_t i; (i = next++) < runs;) {
      try {
        Config c = config;
        if (o.random_phases) draw_disturbance_phases(c, o.seeds[i]);
        results[i] = simulate(c, sc, o.seeds[i], o.consecutive);
        results[i].u.resize(0, 0);  // keep only what the statistics need
        results[i].d.resize(0, 0);
        results[i].d_star.resize(0, 0);
        for (auto& ob : results[i].observers) ob.r.resize(0, 0), ob.r_norm.clear(), ob.alarm.clear();
      } catch (...) {
        std::lock_guard<std::mutex> lock(failure_mutex);
        if (!failure) failure = std::current_exception();
        next = runs;
      }
      ++done;
    }
  };
  const unsigned threads = std::max(1u, std::min<unsigned>(o.threads ? o.threads : std::thread::hardware_concurrency(),
                                                          unsigned(runs)));
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(worker);
  if (o.progress) {
    std::thread last(worker);  // the calling thread reports progress while the pool works
    for (int tick = 0; done < runs; ++tick) {
      if (tick % 20 == 0) o.progress(done, runs);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    last.join();
    o.progress(done, runs);
  } else {
    worker();
  }
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);

  std::vector<ObserverStats> out;
  for (std::size_t j = 0; j < config.observers.size(); ++j) {
    ObserverStats s;
    s.name = config.observers[j].name;
    std::vector<double> missed, false_alarms;
    const auto& first_events = results.front().observers[j].events;
    std::vector<std::vector<double>> delay(first_events.size()), confirmed(first_events.size());
    s.undetected.assign(first_events.size(), 0);
    s.unconfirmed.assign(first_events.size(), 0);
    for (const auto& e : first_events) s.events.push_back(config.fault_names[e.channel] + "@" + std::to_string(e.onset));
    for (const auto& r : results) {
      const auto& ob = r.observers[j];
      missed.push_back(100 * ob.rates.missed_rate());
      false_alarms.push_back(100 * ob.rates.false_rate());
      for (std::size_t e = 0; e < ob.events.size() && e < delay.size(); ++e) {
        if (ob.events[e].detected) delay[e].push_back(double(ob.events[e].delay()));
        else ++s.undetected[e];
        if (ob.events[e].confirmed) confirmed[e].push_back(double(ob.events[e].confirmed_delay()));
        else ++s.unconfirmed[e];
      }
    }
    s.missed = stats(missed);
    s.false_alarms = stats(false_alarms);
    for (std::size_t e = 0; e < delay.size(); ++e) {
      s.delay.push_back(stats(delay[e]));
      s.confirmed.push_back(stats(confirmed[e]));
    }
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace sfd::app
