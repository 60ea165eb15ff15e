#include "sfd_app/onsets.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>

#include "sfd/error.hpp"
#include "sfd_app/design_report.hpp"
#include "sfd_app/monte_carlo.hpp"
#include "sfd_app/simulation.hpp"

namespace {

const std::filesystem::path onsets_paper = std::filesystem::path(SFD_SOURCE_DIR) / "examples" / "paper.json";

std::string onsets_paper_text() {
  std::ifstream in(onsets_paper);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The first and last faulty sample of a scenario.
std::pair<int, int> onsets_pattern(const sfd::app::Scenario& sc) {
  int first = 1 << 30, last = -1;
  for (const auto& channel : sc.faults)
    for (const auto& seg : channel) first = std::min(first, seg.from), last = std::max(last, seg.to);
  return {first, last};
}

}  // namespace

TEST_CASE("onsets: every drawn shift keeps the whole pattern inside its range, and only those", "[app][onsets]") {
  const auto c = sfd::app::load_config(onsets_paper);
  for (const auto& sc : c.scenarios) {
    CAPTURE(sc.name);
    const auto range = sfd::app::onset_shifts(sc, c);
    REQUIRE(!range.empty());
    const auto [first, last] = onsets_pattern(sc);
    // The range's ends are where the pattern touches the transient and the run's end.
    CHECK(first + range.low == c.transient);
    CHECK(last + range.high == c.samples - 1);
    for (int shift : {range.low, range.high, (range.low + range.high) / 2}) {
      const auto moved = sfd::app::shifted(sc, shift, c.samples);
      const auto [f, l] = onsets_pattern(moved);
      CHECK(f == first + shift);
      CHECK(l == last + shift);  // nothing cut
      for (std::size_t j = 0; j < sc.faults.size(); ++j) CHECK(moved.faults[j].size() == sc.faults[j].size());
    }
    // Stratified: one shift in each of n equal parts of the range, all inside.
    for (int n : {1, 4, 9}) {
      const auto shifts = sfd::app::spread_shifts(range, n, 77);
      REQUIRE(int(shifts.size()) == n);
      for (int i = 0; i < n; ++i) {
        CHECK(shifts[std::size_t(i)] >= range.low + int(double(i) * range.count() / n));
        CHECK(shifts[std::size_t(i)] <= std::min(range.high, range.low + int(double(i + 1) * range.count() / n)));
      }
      CHECK(shifts == sfd::app::spread_shifts(range, n, 77));  // seeded
    }
    CHECK(sfd::app::spread_shifts(range, 8, 1) != sfd::app::spread_shifts(range, 8, 2));
  }
}

TEST_CASE("onsets: a scenario's onset range is read, checked and used", "[app][onsets]") {
  const std::string text = onsets_paper_text();
  auto with = [&](const std::string& onsets) {
    std::string t = text;
    const std::string anchor = "\"name\": \"type1\",";
    t.replace(t.find(anchor), anchor.size(), anchor + " \"onsets\": " + onsets + ",");
    return sfd::app::parse_config(t, onsets_paper);
  };
  const auto c = with("[300, 500]");
  const auto range = sfd::app::onset_shifts(c.scenarios[0], c);
  CHECK(range.low == 300 - 400);
  CHECK(range.high == 500 - 400);
  // The pattern of type1 spans 400..1400: from an onset of 1000 its end would pass the run's 2000 samples.
  const auto c2 = with("[900, 1500]");
  CHECK(sfd::app::onset_shifts(c2.scenarios[0], c2).high == 999 - 400);
  CHECK_THROWS_WITH(with("[1200, 1500]"), Catch::Contains("scenarios[0].onsets: no onset in [1200, 1500] keeps the whole fault pattern"));
  CHECK_THROWS_WITH(with("[500, 300]"), Catch::Contains("scenarios[0].onsets: first 500 is after last 300"));
  CHECK_THROWS_WITH(with("[300]"), Catch::Contains("scenarios[0].onsets: must be [first, last]"));
  CHECK_THROWS_WITH(with("[300, 2000]"), Catch::Contains("scenarios[0].onsets[1]"));
}

TEST_CASE("onsets: each_fault draws every fault channel at its own onset, in any order, inside the range",
          "[app][onsets]") {
  std::string text = onsets_paper_text();
  const std::string anchor = "\"name\": \"type1\",";
  text.replace(text.find(anchor), anchor.size(), anchor + " \"onset_draw\": \"each_fault\",");
  const auto c = sfd::app::parse_config(text, onsets_paper);
  const auto& sc = c.scenarios[0];  // f_act 400..600, f_sens 1200..1400
  REQUIRE(sc.onset_draw == sfd::app::Scenario::OnsetDraw::EachFault);
  for (std::size_t j = 0; j < 2; ++j) {  // each channel's block fits from the transient to the run's end
    const auto r = sfd::app::channel_shifts(sc, j, c);
    CHECK(sc.faults[j].front().from + r.low == c.transient);
    CHECK(sc.faults[j].back().to + r.high == c.samples - 1);
  }
  int sensor_first = 0, apart = 0;
  for (std::uint64_t seed = 1; seed <= 400; ++seed) {
    const auto moved = sfd::app::drawn_onsets(sc, c, seed);
    const auto& a = moved.faults[0].front();
    const auto& b = moved.faults[1].front();
    CHECK(a.to - a.from == 200);  // each block whole, moved as one
    CHECK(b.to - b.from == 200);
    CHECK((a.from >= c.transient && a.to <= c.samples - 1 && b.from >= c.transient && b.to <= c.samples - 1));
    sensor_first += b.from < a.from;
    apart += b.from > a.to || a.from > b.to;
    CHECK(sfd::app::drawn_onsets(sc, c, seed).faults[1].front().from == b.from);  // seeded
  }
  // Two blocks of 200 samples at independent uniform onsets in 1600: each order about half the time,
  // overlapping with probability about 2 * 200 / 1600 = 25 %.
  CHECK(sensor_first > 150);
  CHECK(sensor_first < 250);
  CHECK(apart > 250);
  CHECK(apart < 360);
  // Training copies: one per stratum for each channel, the strata paired in a drawn order.
  const auto copies = sfd::app::spread_onsets(sc, c, 8, 2001);
  REQUIRE(copies.size() == 8);
  int reversed = 0;
  for (const auto& m : copies) reversed += m.faults[1].front().from < m.faults[0].front().from;
  CHECK(reversed > 0);
  CHECK(reversed < 8);
  // The default moves the whole pattern: the order and spacing of the file.
  const auto pattern = sfd::app::load_config(onsets_paper);
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const auto m = sfd::app::drawn_onsets(pattern.scenarios[0], pattern, seed);
    CHECK(m.faults[1].front().from - m.faults[0].front().from == 800);
  }
  std::string bad = onsets_paper_text();
  bad.replace(bad.find(anchor), anchor.size(), anchor + " \"onset_draw\": \"each\",");
  CHECK_THROWS_WITH(sfd::app::parse_config(bad, onsets_paper),
                    Catch::StartsWith("scenarios[0].onset_draw: must be \"pattern\""));
}

TEST_CASE("onsets: a scenario of two faults splits into one fault at a time", "[app][onsets]") {
  const auto c = sfd::app::load_config(onsets_paper);
  const auto singles = sfd::app::single_faults(c.scenarios[1], c.fault_names);
  REQUIRE(singles.size() == 2);
  CHECK(singles[0].name == "type2/f_act");
  CHECK(singles[0].faults[0].size() == 3);
  CHECK(singles[0].faults[1].empty());
  CHECK(singles[1].faults[0].empty());
  CHECK(singles[1].faults[1] .size() == 3);
  auto one = c.scenarios[0];
  one.faults[1].clear();
  CHECK(sfd::app::single_faults(one, c.fault_names).empty());
}

TEST_CASE("onsets: random onset sets are seeded draws of whole simulated runs", "[app][onsets]") {
  const auto c = sfd::app::load_config(onsets_paper);
  sfd::app::MonteCarloOptions o;
  o.seeds = {1, 2};
  const auto table = sfd::app::random_onsets(c, c.scenarios[0], 3, o);
  REQUIRE(table.size() == c.observers.size());
  REQUIRE(table[0].missed.size() == 3);
  // Set 1 is the scenario at the shift drawn from seed 3002 with phases drawn from it, run at both seeds.
  sfd::app::Config c1 = c;
  sfd::app::draw_disturbance_phases(c1, sfd::app::first_random_onset_seed + 1);
  const auto range = sfd::app::onset_shifts(c.scenarios[0], c);
  const auto moved = sfd::app::shifted(c.scenarios[0], sfd::app::drawn_shift(range, sfd::app::first_random_onset_seed + 1), c.samples);
  double missed = 0, false_alarms = 0;
  for (std::uint64_t seed : o.seeds) {
    const auto run = sfd::app::simulate(c1, moved, seed);
    missed += 100 * run.observers[0].rates.missed_rate() / 2;
    false_alarms += 100 * run.observers[0].rates.false_rate() / 2;
  }
  CHECK(table[0].missed[1] == Approx(missed).epsilon(1e-12));
  CHECK(table[0].false_alarms[1] == Approx(false_alarms).epsilon(1e-12));
  CHECK(table[0].missed_stats.max >= table[0].missed_stats.mean);
  CHECK(table[0].missed_stats.min <= table[0].missed_stats.mean);
}

TEST_CASE("onsets: a fault inside another's residual tail is masked, and alone it is missed", "[app][onsets]") {
  // A large actuator step, then a sensor offset too small to detect, starting
  // while the step's residual is still above the threshold: the seen table
  // must not credit the small fault with the step's alarm.
  std::string t = onsets_paper_text();
  auto replace = [&](const std::string& from, const std::string& to) {
    const auto at = t.find(from);
    REQUIRE(at != std::string::npos);
    t.replace(at, from.size(), to);
  };
  replace("{\"from\": 400, \"to\": 600, \"value\": 0.3}", "{\"from\": 400, \"to\": 600, \"value\": 30}");
  replace("{\"from\": 1200, \"to\": 1400, \"value\": -0.4}", "{\"from\": 601, \"to\": 640, \"value\": 0.0001}");
  auto c = sfd::app::parse_config(t, onsets_paper);
  c.scenarios.resize(1);
  const auto ev = sfd::app::evaluate_observers(c, {1, 2, 3}, 150, 0);
  REQUIRE(ev.single.size() == 2);
  const auto& seen = ev.seen[0].observers[0];  // the paper's observer
  REQUIRE(seen.events.size() == 2);
  CHECK(seen.masked[1] == 3);       // every run: the alarm of the step was still on
  CHECK(seen.undetected[1] == 0);   // and so the event is not counted as detected
  CHECK(seen.confirmed[1].count == 0);
  const auto& alone = ev.single[1].observers[0];  // type1/f_sens
  CHECK(ev.single[1].scenario.name == "type1/f_sens");
  CHECK(alone.masked[0] == 0);
  CHECK(alone.missed.mean > 90);    // the small offset alone is missed
  CHECK(seen.missed.mean < 0.5 * alone.missed.mean);  // what the joint run credited it
}
