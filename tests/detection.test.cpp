#include "sfd/detection.hpp"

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
}  // namespace

TEST_CASE("detection: delays per event, hand-counted", "[detection]") {
  //                               k: 0123456789012345678901234
  const auto alarm = bits(/*     */ "0100011011111000010000111");
  const std::vector<std::vector<bool>> active{
      bits(/* channel 0 */ "0000111111100000000000000"),   // onset 4, end 10
      bits(/* channel 1 */ "0000000000000001111000000"),   // onset 15, end 18
      bits(/* channel 2 */ "0000000000000000000011111")};  // onset 20, end 24
  const auto ev = sfd::fault_events(alarm, active, 2, 3);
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
  CHECK(sfd::channel_missed_rate(alarm, active[0], 2) == Approx(2.0 / 7));
  CHECK(sfd::channel_missed_rate(alarm, active[1], 2) == Approx(3.0 / 4));
  // An event that starts inside the transient is skipped; an undetected one is reported as such.
  const auto ev2 = sfd::fault_events(bits("0000000000"), {bits("1100011000")}, 2, 3);
  REQUIRE(ev2.size() == 1);
  CHECK(ev2[0].onset == 5);
  CHECK_FALSE(ev2[0].detected);
  CHECK_THROWS_WITH(sfd::fault_events(bits("01"), {bits("011")}, 0), "active: channel 0 has 3 samples, the alarms have 2");
}

TEST_CASE("threshold: the false-rate rule is the empirical quantile of a known distribution", "[threshold]") {
  sfd::UniformNoise u(3);
  std::vector<double> r(100000);
  for (auto& x : r) x = u.unit();  // uniform on [0, 1): P(x > t) = 1 − t
  for (double rate : {0.01, 0.05, 0.1, 0.5}) {
    CAPTURE(rate);
    const double t = sfd::threshold_for_false_rate(r, rate);
    CHECK(t == Approx(1 - rate).margin(0.005));
    std::size_t above = 0;
    for (double x : r) above += x > t;
    CHECK(above <= std::size_t(rate * r.size()));
    CHECK(above >= std::size_t(rate * r.size()) - 1);
  }
  CHECK(sfd::threshold_for_false_rate({1, 2, 3, 4}, 0.0) == 4);
  CHECK(sfd::threshold_from_peak({0.5, -0.0, 2.0}, 1.5) == 3.0);
  CHECK_THROWS_WITH(sfd::threshold_for_false_rate({1.0}, 1.0), "false_rate: must lie in [0, 1), got 1");
  CHECK_THROWS_WITH(sfd::threshold_for_false_rate({}, 0.1), "threshold: needs fault-free samples");
}
