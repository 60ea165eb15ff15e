#include "sfd_app/monte_carlo.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <catch2/catch.hpp>

#include "sfd_app/simulation.hpp"

TEST_CASE("monte carlo: the statistics do not depend on the thread count", "[app][monte_carlo]") {
  const auto c = sfd::app::load_config(std::filesystem::path(SFD_SOURCE_DIR) / "examples" / "paper.json");
  sfd::app::MonteCarloOptions o;
  for (std::uint64_t s = 1; s <= 12; ++s) o.seeds.push_back(s);
  o.random_phases = true;
  std::vector<std::vector<sfd::app::ObserverStats>> all;
  for (unsigned threads : {1u, 2u, 3u}) {
    o.threads = threads;
    all.push_back(sfd::app::monte_carlo(c, c.scenarios[0], o));
  }
  for (std::size_t t = 1; t < all.size(); ++t)
    for (std::size_t j = 0; j < all[0].size(); ++j) {
      CHECK(all[t][j].missed.mean == all[0][j].missed.mean);
      CHECK(all[t][j].false_alarms.p95 == all[0][j].false_alarms.p95);
      CHECK(all[t][j].delay[0].mean == all[0][j].delay[0].mean);
      CHECK(all[t][j].confirmed[1].max == all[0][j].confirmed[1].max);
    }
  // One seed alone equals a plain run with that seed (no random phases).
  o.seeds = {5};
  o.random_phases = false;
  const auto one = sfd::app::monte_carlo(c, c.scenarios[0], o);
  const auto run = sfd::app::simulate(c, c.scenarios[0], 5);
  CHECK(one[0].missed.mean == Approx(100 * run.observers[0].rates.missed_rate()));
  CHECK(one[0].delay[0].mean == double(run.observers[0].events[0].delay()));
}

TEST_CASE("monte carlo: statistics of a known sample", "[app][monte_carlo]") {
  std::vector<double> v;
  for (int i = 1; i <= 100; ++i) v.push_back(double(101 - i));
  const auto s = sfd::app::stats(v);
  CHECK(s.mean == 50.5);
  CHECK(s.min == 1);
  CHECK(s.max == 100);
  CHECK(s.p95 == 95);  // nearest rank: the 95th of 100
  CHECK(s.count == 100);
  CHECK(std::isnan(sfd::app::stats({}).mean));
  CHECK(sfd::app::stats({3.0}).p95 == 3.0);
}

TEST_CASE("moving RMS: against the obvious sum over the window", "[app][rms]") {
  std::vector<double> x;
  for (int k = 0; k < 10000; ++k) x.push_back(std::sin(0.1 * k) + 0.01 * k);
  const auto fast = sfd::app::moving_rms(x, 37);
  for (std::size_t k = 0; k < x.size(); k += 97) {
    double s = 0;
    const std::size_t from = k + 1 >= 37 ? k + 1 - 37 : 0;
    for (std::size_t i = from; i <= k; ++i) s += x[i] * x[i];
    CHECK(fast[k] == Approx(std::sqrt(s / double(k + 1 - from))).epsilon(1e-12));
  }
  CHECK(sfd::app::moving_rms({3.0, 4.0}, 1) == std::vector<double>{3.0, 4.0});
  CHECK_THROWS_WITH(sfd::app::moving_rms({1.0}, 0), "rms_window: must be >= 1, got 0");
  // A window longer than the run is the RMS so far, and costs the run's length:
  // 2^31 - 1 samples of window held up front would be 17 GB.
  const auto whole = sfd::app::moving_rms({3.0, 4.0, 12.0}, std::numeric_limits<int>::max());
  CHECK(whole[1] == Approx(std::sqrt(12.5)).epsilon(1e-15));
  CHECK(whole[2] == Approx(std::sqrt(169.0 / 3)).epsilon(1e-15));
}

TEST_CASE("monte carlo: value counts give the statistics of the sorted sample", "[app][monte_carlo]") {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<double> v(1 + rng() % 300);
    for (auto& x : v) x = double(rng() % 40) / 7.0;  // few distinct values, many repeats
    sfd::app::ValueCounts counts;
    for (double x : v) counts.add(x);
    std::sort(v.begin(), v.end());
    double sum = 0;
    for (double x : v) sum += x;
    const auto s = counts.stats();
    CHECK(s.mean == sum / double(v.size()));
    CHECK(s.min == v.front());
    CHECK(s.max == v.back());
    CHECK(s.p95 == v[std::size_t(std::ceil(0.95 * double(v.size()))) - 1]);
    CHECK(s.count == v.size());
    CHECK(counts.distinct() <= 40);
  }
  sfd::app::ValueCounts with_nan;
  with_nan.add(std::numeric_limits<double>::quiet_NaN());
  CHECK(with_nan.stats().count == 0);
}

TEST_CASE("monte carlo: records arrive in seed order and merge in any grouping to the same bits", "[app][monte_carlo]") {
  const auto c = sfd::app::load_config(std::filesystem::path(SFD_SOURCE_DIR) / "examples" / "paper.json");
  sfd::app::MonteCarloOptions o;
  for (std::uint64_t s = 11; s <= 20; ++s) o.seeds.push_back(s);
  o.threads = 3;
  o.random_phases = true;
  std::vector<sfd::app::RunRecord> records;
  o.on_run = [&](const sfd::app::RunRecord& r) { records.push_back(r); };
  const auto whole = sfd::app::monte_carlo(c, c.scenarios[1], o);
  REQUIRE(records.size() == 10);
  for (std::size_t i = 0; i < records.size(); ++i) CHECK(records[i].seed == o.seeds[i]);
  // Two shards, folded in reverse order: the same statistics, bit for bit.
  sfd::app::MonteCarloSummary merged(c.fault_names);
  for (std::size_t i = records.size(); i-- > 0;) merged.add(records[i]);
  const auto again = merged.stats();
  REQUIRE(again.size() == whole.size());
  for (std::size_t j = 0; j < whole.size(); ++j) {
    CHECK(again[j].missed.mean == whole[j].missed.mean);
    CHECK(again[j].false_alarms.p95 == whole[j].false_alarms.p95);
    CHECK(again[j].events == whole[j].events);
    for (std::size_t e = 0; e < whole[j].events.size(); ++e) {
      CHECK(again[j].delay[e].mean == whole[j].delay[e].mean);
      CHECK(again[j].unconfirmed[e] == whole[j].unconfirmed[e]);
    }
  }
  // A record of another scenario does not merge.
  auto other = records.front();
  other.observers.front().events.clear();
  CHECK_THROWS_WITH(merged.add(other), Catch::Contains("fault event(s), the first run"));
}
