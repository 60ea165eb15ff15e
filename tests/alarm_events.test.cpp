#include "sfd/alarm_events.hpp"

#include <random>
#include <vector>

#include <catch2/catch.hpp>

namespace {

struct Event {
  std::size_t start, cleared;  // cleared = size if still open
  bool confirmed;
  std::size_t confirmed_at;
};

// The events of a whole alarm sequence, found by looking at it as a whole.
std::vector<Event> events_of(const std::vector<bool>& a, std::size_t confirm, std::size_t clear) {
  std::vector<Event> out;
  std::size_t k = 0;
  const std::size_t n = a.size();
  while (k < n) {
    if (!a[k]) {
      ++k;
      continue;
    }
    Event e{k, n, false, 0};
    // cleared: the first e >= start whose `clear` samples up to it are all quiet
    for (std::size_t j = k + clear; j <= n; ++j) {
      bool quiet = true;
      for (std::size_t i = j - clear; i < j; ++i) quiet = quiet && !a[i];
      if (quiet && j - clear > k) {
        e.cleared = j - 1;
        break;
      }
    }
    for (std::size_t c = k + confirm - 1; c < e.cleared && c < n; ++c) {
      bool run = true;
      for (std::size_t i = c + 1 - confirm; i <= c; ++i) run = run && a[i];
      if (run) {
        e.confirmed = true, e.confirmed_at = c;
        break;
      }
    }
    out.push_back(e);
    k = e.cleared + 1;
  }
  return out;
}

}  // namespace

TEST_CASE("alarm events one sample at a time equal those of the whole sequence", "[alarm_events]") {
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 300; ++trial) {
    const std::size_t confirm = 1 + rng() % 6, clear = 1 + rng() % 6, n = 50 + rng() % 400;
    const double p = 0.05 + 0.9 * double(rng() % 1000) / 1000;
    std::vector<bool> a(n);
    std::bernoulli_distribution alarm(p);
    for (std::size_t k = 0; k < n; ++k) a[k] = alarm(rng);
    const auto truth = events_of(a, confirm, clear);
    sfd::AlarmEventTracker t(confirm, clear);
    std::vector<Event> seen;
    for (std::size_t k = 0; k < n; ++k) {
      const unsigned c = t.add(a[k], double(k));
      if (c & sfd::AlarmEventTracker::Started) seen.push_back({k, n, false, 0});
      if (c & sfd::AlarmEventTracker::Confirmed) {
        REQUIRE(!seen.empty());
        seen.back().confirmed = true, seen.back().confirmed_at = k;
        CHECK(t.confirmed_alarm());
      }
      if (c & sfd::AlarmEventTracker::Cleared) {
        REQUIRE(!seen.empty());
        seen.back().cleared = k;
        CHECK(t.cleared_at() == k);
        CHECK_FALSE(t.open());
      }
    }
    REQUIRE(seen.size() == truth.size());
    for (std::size_t i = 0; i < seen.size(); ++i) {
      INFO("trial " << trial << ", event " << i);
      CHECK(seen[i].start == truth[i].start);
      CHECK(seen[i].cleared == truth[i].cleared);
      CHECK(seen[i].confirmed == truth[i].confirmed);
      if (truth[i].confirmed) CHECK(seen[i].confirmed_at == truth[i].confirmed_at);
    }
  }
}

TEST_CASE("an alarm event keeps its peak and alarm count", "[alarm_events]") {
  sfd::AlarmEventTracker t(2, 2);
  const double s[] = {0, 3, 5, 0, 4, 0, 0, 7};
  const bool a[] = {false, true, true, false, true, false, false, true};
  unsigned last = 0;
  for (int k = 0; k < 8; ++k) {
    last = t.add(a[k], s[k]);
    if (k == 6) {
      CHECK((last & sfd::AlarmEventTracker::Cleared));
      CHECK(t.peak() == 5);
      CHECK(t.alarms() == 3);
      CHECK(t.start() == 1);
      CHECK(t.confirmed_at() == 2);
    }
  }
  CHECK((last & sfd::AlarmEventTracker::Started));
  CHECK(t.peak() == 7);
}
