#include "sfd/evaluation.hpp"

#include <random>

#include <catch2/catch.hpp>

#include "sfd/noise.hpp"
#include "sfd/threshold.hpp"

namespace {
std::vector<bool> bits(const char* s) {
  std::vector<bool> v;
  for (; *s; ++s)
    if (*s == '1' || *s == '0') v.push_back(*s == '1');
  return v;
}

/// The evaluator fed a whole record at once.
sfd::AlarmEvaluator evaluate(const std::vector<bool>& alarm, const std::vector<std::vector<bool>>& active,
                             std::size_t transient, std::size_t consecutive) {
  sfd::AlarmEvaluator e(active.size(), transient, consecutive);
  std::vector<bool> now(active.size());
  for (std::size_t k = 0; k < alarm.size(); ++k) {
    for (std::size_t j = 0; j < active.size(); ++j) now[j] = active[j][k];
    e.add(alarm[k], now);
  }
  return e;
}

/// The slow obvious reading of docs/method.md §5.1, with the whole record at
/// hand: for each event, scan forward from its onset.
std::vector<sfd::FaultEvent> events_by_scanning(const std::vector<bool>& alarm,
                                                const std::vector<std::vector<bool>>& active, std::size_t transient,
                                                std::size_t consecutive) {
  const std::size_t N = alarm.size();
  std::vector<sfd::FaultEvent> events;
  for (std::size_t j = 0; j < active.size(); ++j)
    for (std::size_t k = 0; k < N;) {
      if (!active[j][k]) {
        ++k;
        continue;
      }
      sfd::FaultEvent e;
      e.channel = j;
      e.onset = k;
      while (k < N && active[j][k]) ++k;
      e.end = k - 1;
      if (e.onset < transient) continue;
      // An alarm on since before the onset says nothing: the search starts at its first quiet sample.
      std::size_t from = e.onset;
      if (e.onset > 0 && alarm[e.onset - 1]) {
        while (from <= e.end && alarm[from]) ++from;
        if (from > e.end) {
          e.masked = true;
          events.push_back(e);
          continue;
        }
      }
      for (std::size_t i = from; i <= e.end; ++i)
        if (alarm[i]) {
          e.detected = true;
          e.first_alarm = i;
          break;
        }
      // The first run of `consecutive` alarms from the onset on; the search
      // gives up at the first quiet sample at or after the end.
      for (std::size_t start = from; start < N; ++start) {
        std::size_t run = 0;
        while (start + run < N && alarm[start + run] && run < consecutive) ++run;
        if (run == consecutive) {
          if (start <= e.end) e.confirmed = true, e.confirmed_alarm = start;
          break;
        }
        if (start + run < N && start + run >= e.end) break;  // quiet at or after the end
        start += run;                                        // skip the short run and its quiet sample
      }
      events.push_back(e);
    }
  return events;
}
}  // namespace

TEST_CASE("evaluation: delays per event, hand-counted", "[evaluation]") {
  //                               k: 0123456789012345678901234
  const auto alarm = bits(/*     */ "0100011011111000010000111");
  const std::vector<std::vector<bool>> active{
      bits(/* channel 0 */ "0000111111100000000000000"),   // onset 4, end 10
      bits(/* channel 1 */ "0000000000000001111000000"),   // onset 15, end 18
      bits(/* channel 2 */ "0000000000000000000011111")};  // onset 20, end 24
  const auto evaluator = evaluate(alarm, active, 2, 3);
  const auto ev = evaluator.events();
  REQUIRE(ev.size() == 3);
  // Channel 0: first alarm at 5 (delay 1); alarms 5,6 then 7 is 0; 8..12 gives 3 in a row from 8 (delay 4).
  CHECK(ev[0].onset == 4);
  CHECK(ev[0].end == 10);
  CHECK(ev[0].detected);
  CHECK(ev[0].delay() == 1);
  CHECK(ev[0].confirmed);
  CHECK(ev[0].confirmed_delay() == 4);
  // Channel 1: one alarm at 17 (delay 2), never 3 in a row.
  CHECK(ev[1].detected);
  CHECK(ev[1].delay() == 2);
  CHECK_FALSE(ev[1].confirmed);
  // Channel 2: alarms 22, 23, 24 → first at 22, confirmed at 22.
  CHECK(ev[2].delay() == 2);
  CHECK(ev[2].confirmed);
  CHECK(ev[2].confirmed_delay() == 2);
  // Missed per channel after the transient: channel 0 has 7 faulty samples, missed at 4 and 7 → 2/7.
  CHECK(evaluator.channel_missed()[0] == Approx(2.0 / 7));
  CHECK(evaluator.channel_missed()[1] == Approx(3.0 / 4));
  // Overall: samples 2..24, faulty 7 + 4 + 5 = 16 with 2 + 3 + 2 missed; 7 fault-free, alarms at 11 and 12.
  CHECK(evaluator.rates().faulty == 16);
  CHECK(evaluator.rates().missed == 7);
  CHECK(evaluator.rates().fault_free == 7);
  CHECK(evaluator.rates().false_alarms == 2);
  // An event that starts inside the transient is skipped; an undetected one is reported as such.
  const auto ev2 = evaluate(bits("0000000000"), {bits("1100011000")}, 2, 3).events();
  REQUIRE(ev2.size() == 1);
  CHECK(ev2[0].onset == 5);
  CHECK_FALSE(ev2[0].detected);
  // A channel never active has no missed rate (not 0 %).
  CHECK(std::isnan(evaluate(bits("0101"), {bits("0000")}, 0, 2).channel_missed()[0]));
  sfd::AlarmEvaluator e(2, 0, 3);
  CHECK_THROWS_WITH(e.add(true, {true}), "active: 1 fault channel(s) at sample 0, expected 2");
  CHECK_THROWS_WITH(sfd::AlarmEvaluator(1, 0, 0), "consecutive: must be >= 1");
}

TEST_CASE("evaluation: a recovery window leaves the samples after a fault out of the false alarms", "[evaluation]") {
  // The obvious reading: sample k is fault-free and counted unless some fault
  // was active at one of k − recovery … k − 1.
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 2000; ++trial) {
    CAPTURE(trial);
    const std::size_t N = 1 + rng() % 80, channels = 1 + rng() % 3, transient = rng() % 8, recovery = rng() % 12;
    std::vector<bool> alarm(N);
    std::vector<std::vector<bool>> active(channels, std::vector<bool>(N));
    for (std::size_t k = 0; k < N; ++k) {
      alarm[k] = rng() % 3 == 0;
      for (auto& a : active) a[k] = rng() % 5 == 0;
    }
    sfd::AlarmEvaluator e(channels, transient, 3, recovery), plain(channels, transient, 3);
    std::vector<bool> now(channels);
    std::size_t fault_free = 0, false_alarms = 0;
    for (std::size_t k = 0; k < N; ++k) {
      bool any = false, recent = false;
      for (std::size_t j = 0; j < channels; ++j) {
        now[j] = active[j][k];
        any = any || now[j];
        for (std::size_t i = k >= recovery ? k - recovery : 0; i < k; ++i) recent = recent || active[j][i];
      }
      e.add(alarm[k], now);
      plain.add(alarm[k], now);
      if (k >= transient && !any && !recent) ++fault_free, false_alarms += alarm[k];
    }
    CHECK(e.rates().fault_free == fault_free);
    CHECK(e.rates().false_alarms == false_alarms);
    // Faulty samples, misses and events do not change.
    CHECK(e.rates().faulty == plain.rates().faulty);
    CHECK(e.rates().missed == plain.rates().missed);
    CHECK(e.events().size() == plain.events().size());
  }
  //                                       k: 0123456789
  const auto ev = evaluate(bits("0000011100"), {bits("0011000000")}, 0, 1);  // recovery 0
  CHECK(ev.rates().false_alarms == 3);
  sfd::AlarmEvaluator r(1, 0, 1, 3);
  for (std::size_t k = 0; k < 10; ++k) r.add(bits("0000011100")[k], {bits("0011000000")[k]});
  CHECK(r.rates().fault_free == 5);    // 0, 1 and 7, 8, 9: samples 4, 5, 6 settle after the fault at 2..3
  CHECK(r.rates().false_alarms == 1);  // the alarm at 7
}

TEST_CASE("evaluation: an alarm already on at the onset masks the event, not detects it", "[evaluation]") {
  //                               k: 01234567890123456789
  const auto alarm = bits(/*     */ "00011111110111100111");
  const std::vector<std::vector<bool>> active{
      bits(/* channel 0 */ "00011110000000000000"),   // onset 3: nothing before it, a true detection
      bits(/* channel 1 */ "00000011100000000000"),   // onset 6, end 8: the alarm of 3..9 runs through it
      bits(/* channel 2 */ "00000000011110000000"),   // onset 9: on at 8, quiet at 10, again from 11
      bits(/* channel 3 */ "00000000000000000110")};  // onset 17: 16 was quiet
  const auto ev = evaluate(alarm, active, 0, 3).events();
  REQUIRE(ev.size() == 4);
  CHECK_FALSE(ev[0].masked);
  CHECK(ev[0].delay() == 0);
  CHECK(ev[1].masked);  // never "detected with delay 0"
  CHECK_FALSE(ev[1].detected);
  CHECK_FALSE(ev[1].confirmed);
  CHECK_FALSE(ev[2].masked);  // the alarm went quiet at 10 inside the event: searched from there
  CHECK(ev[2].first_alarm == 11);
  CHECK(ev[2].confirmed_alarm == 11);
  CHECK_FALSE(ev[3].masked);
  CHECK(ev[3].delay() == 0);
}

TEST_CASE("evaluation: a fault's tail is counted until the alarm is quiet, and its false alarms", "[evaluation]") {
  //                               k: 0123456789012345
  const auto alarm = bits(/*     */ "0001111101100110");
  const auto active = bits(/*    */ "0001110000000000");  // ends at 5: the tail starts at 6
  // consecutive 2: alarms 6, 7, quiet 8, alarm 9, 10, quiet 11, 12: the residual settled at 11
  sfd::AlarmEvaluator e(1, 0, 2);
  sfd::AlarmEvaluator with_recovery(1, 0, 2, 1);  // sample 6 is not a false alarm then
  for (std::size_t k = 0; k < alarm.size(); ++k) {
    e.add(alarm[k], {active[k]});
    with_recovery.add(alarm[k], {active[k]});
  }
  CHECK(e.longest_tail() == 5);         // samples 6..10
  CHECK(e.tail_false_alarms() == 4);    // 6, 7, 9, 10 (13, 14 are after the tail)
  CHECK(e.rates().false_alarms == 6);
  CHECK(with_recovery.longest_tail() == 5);
  CHECK(with_recovery.tail_false_alarms() == 3);
  // False alarms within a given number of samples after a faulty one (a tail known
  // in advance): within 4 of the fault's end at 5, samples 6..9 hold alarms 6, 7, 9;
  // with the recovery window of 1, sample 6 is not a false alarm at all.
  sfd::AlarmEvaluator within(1, 0, 2), within_recovery(1, 0, 2, 1), unasked(1, 0, 2);
  within.count_false_alarms_within(4);
  within_recovery.count_false_alarms_within(4);
  for (std::size_t k = 0; k < alarm.size(); ++k) {
    within.add(alarm[k], {active[k]});
    within_recovery.add(alarm[k], {active[k]});
    unasked.add(alarm[k], {active[k]});
  }
  CHECK(within.false_alarms_within() == 3);
  CHECK(within_recovery.false_alarms_within() == 2);
  CHECK(unasked.false_alarms_within() == 0);
  CHECK(within.rates().false_alarms == e.rates().false_alarms);  // counting them changes no rate
  // A tail the record's end cuts counts up to its last alarm.
  sfd::AlarmEvaluator cut(1, 0, 3);
  const auto a2 = bits("011110110"), f2 = bits("011000000");
  for (std::size_t k = 0; k < a2.size(); ++k) cut.add(a2[k], {f2[k]});
  CHECK(cut.longest_tail() == 5);  // samples 3..7, then one quiet sample and the end
  // And one the next fault cuts: alarms 3..6 run into the fault at 8 (quiet at 7).
  sfd::AlarmEvaluator next(1, 0, 3);
  const auto a3 = bits("0111111011"), f3 = bits("0110000011");
  for (std::size_t k = 0; k < a3.size(); ++k) next.add(a3[k], {f3[k]});
  CHECK(next.longest_tail() == 4);
  CHECK(next.tail_false_alarms() == 4);
}

TEST_CASE("evaluation: one sample at a time equals scanning the whole record, 3000 random records",
          "[evaluation]") {
  std::mt19937_64 rng(7);
  std::size_t compared = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    CAPTURE(trial);
    const std::size_t N = 1 + rng() % 60, channels = 1 + rng() % 3, transient = rng() % 8,
                      consecutive = 1 + rng() % 5;
    const double alarm_density = 0.2 + 0.7 * double(rng() % 100) / 100;
    std::vector<bool> alarm(N);
    for (std::size_t k = 0; k < N; ++k) alarm[k] = double(rng() % 1000) / 1000 < alarm_density;
    std::vector<std::vector<bool>> active(channels, std::vector<bool>(N));
    for (auto& a : active) {
      bool on = rng() % 2;
      for (std::size_t k = 0; k < N; ++k) {
        if (rng() % 6 == 0) on = !on;
        a[k] = on;
      }
    }
    const auto got = evaluate(alarm, active, transient, consecutive).events();
    const auto want = events_by_scanning(alarm, active, transient, consecutive);
    REQUIRE(got.size() == want.size());
    for (std::size_t i = 0; i < got.size(); ++i) {
      CAPTURE(i, want[i].channel, want[i].onset, want[i].end);
      CHECK(got[i].channel == want[i].channel);
      CHECK(got[i].onset == want[i].onset);
      CHECK(got[i].end == want[i].end);
      CHECK(got[i].masked == want[i].masked);
      CHECK(got[i].detected == want[i].detected);
      if (want[i].detected) CHECK(got[i].first_alarm == want[i].first_alarm);
      CHECK(got[i].confirmed == want[i].confirmed);
      if (want[i].confirmed) CHECK(got[i].confirmed_alarm == want[i].confirmed_alarm);
      ++compared;
    }
  }
  CHECK(compared > 5000);
}
