#include "sfd/threshold.hpp"

#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include "sfd/noise.hpp"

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

TEST_CASE("threshold: a rule calibrated on streamed samples equals the rule on the whole pool", "[evaluation][threshold]") {
  sfd::UniformNoise noise(5);
  for (int trial = 0; trial < 300; ++trial) {
    CAPTURE(trial);
    std::vector<double> pool(1 + std::size_t(noise.unit() * 500));
    for (auto& v : pool) v = std::floor(noise.unit() * 40) / 8;  // ties on purpose
    const double rate = trial % 10 == 0 ? 0.0 : noise.unit() * 0.99;
    sfd::ThresholdCalibration quantile({sfd::ThresholdRule::Kind::FalseRate, rate}, pool.size());
    sfd::ThresholdCalibration peak({sfd::ThresholdRule::Kind::PeakFactor, 1.25}, pool.size());
    for (double v : pool) quantile.add(v), peak.add(v);
    CHECK(quantile.threshold() == sfd::threshold_for_false_rate(pool, rate));
    CHECK(peak.threshold() == sfd::threshold_from_peak(pool, 1.25));
  }
  CHECK(sfd::ThresholdCalibration({sfd::ThresholdRule::Kind::Fixed, 0.3}, 0).threshold() == 0.3);
  CHECK_THROWS_WITH(sfd::ThresholdCalibration({sfd::ThresholdRule::Kind::FalseRate, 1.0}, 10),
                    "false_rate: must lie in [0, 1), got 1");
  CHECK_THROWS_WITH(sfd::ThresholdCalibration({sfd::ThresholdRule::Kind::FalseRate, 0.1}, 0).threshold(),
                    "threshold: needs fault-free samples");
  sfd::ThresholdCalibration c({sfd::ThresholdRule::Kind::PeakFactor, 2}, 3);
  CHECK_THROWS_WITH(c.add(std::nan("")), "threshold: a fault-free residual sample is not finite");
}
