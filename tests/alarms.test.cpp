#include "sfd/alarms.hpp"

#include <catch2/catch.hpp>

TEST_CASE("alarms: hand-counted rates", "[alarms]") {
  //            k:  0     1     2     3     4     5     6     7     8     9
  const std::vector<double> r{9.0, 9.0, 0.1, 0.5, 0.6, 0.2, 0.7, 0.1, 0.6, 0.3};
  const std::vector<bool> f{false, false, false, true, true, true, false, false, false, false};
  // transient 2: samples 2…9. Faulty: 3,4,5 (alarm at 3,4; missed 5). Fault-free: 2,6,7,8,9 (alarms 6,8).
  const auto a = sfd::alarm_rates(r, f, 0.4, 2);
  CHECK(a.faulty == 3);
  CHECK(a.missed == 1);
  CHECK(a.fault_free == 5);
  CHECK(a.false_alarms == 2);
  CHECK(a.missed_rate() == Approx(1.0 / 3));
  CHECK(a.false_rate() == Approx(0.4));
  // Equal to the threshold is no alarm (strict >).
  const auto b = sfd::alarm_rates({0.4, 0.4}, {true, false}, 0.4, 0);
  CHECK(b.missed == 1);
  CHECK(b.false_alarms == 0);
}

TEST_CASE("alarms: empty classes give NaN rates, bad input throws", "[alarms][errors]") {
  const auto a = sfd::alarm_rates({1.0, 1.0}, {false, false}, 0.5, 0);
  CHECK(std::isnan(a.missed_rate()));
  CHECK(a.false_rate() == 1.0);
  CHECK_THROWS_WITH(sfd::alarm_rates({1.0}, {false, true}, 0.5, 0), "fault_active: has 2 samples, the residual has 1");
  CHECK_THROWS_WITH(sfd::alarm_rates({1.0}, {false}, -1, 0), "threshold: must be finite and >= 0, got -1");
}
