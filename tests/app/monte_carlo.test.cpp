#include "sfd_app/monte_carlo.hpp"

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
}
