#include "sfd/detection_objective.hpp"

#include <catch2/catch.hpp>

#include "sfd/alarms.hpp"
#include "sfd/observer.hpp"
#include "sfd/paper_example.hpp"
#include "test_support.hpp"

using sfd::MatrixXd;
using sfd::VectorXd;
using sfd::DetectionRecord;
using sfd::test::observer_rates;
using sfd::test::paper_record;

namespace {
using DynObserver = sfd::DynamicObserver<>;
}  // namespace

TEST_CASE("detection objective: record rates equal the observer's alarm rates", "[detection_objective]") {
  const auto model = sfd::nominal_model(sfd::paper::plant());
  const auto g = sfd::paper::gains<double, sfd::Dynamic, sfd::Dynamic, sfd::Dynamic>();
  for (int type : {1, 2}) {
    const auto rec = paper_record(type, 11);
    const auto fast = sfd::record_rates(model, g, rec);
    const auto slow = observer_rates(model, g, rec);
    CHECK(fast.missed == Approx(slow.missed_rate()).margin(1e-15));
    CHECK(fast.false_alarms == Approx(slow.false_rate()).margin(1e-15));
  }
}

TEST_CASE("detection objective: a recovery window counts as the evaluation counts it", "[detection_objective]") {
  const auto model = sfd::nominal_model(sfd::paper::plant());
  const auto g = sfd::paper::gains<double, sfd::Dynamic, sfd::Dynamic, sfd::Dynamic>();
  for (std::size_t recovery : {0u, 1u, 60u, 150u}) {
    CAPTURE(recovery);
    auto rec = paper_record(1, 11);
    const std::vector<bool> active(rec.faulty.begin(), rec.faulty.end());
    rec.faulty = sfd::sample_classes(active, recovery);
    const auto fast = sfd::record_rates(model, g, rec);
    // The observer and the streaming evaluator of simulations and logs.
    DynObserver obs(model.Al, model.B, model.C, g);
    sfd::AlarmEvaluator e(1, std::size_t(rec.transient), 5, recovery);
    for (Eigen::Index k = 0; k < rec.y.size(); ++k)
      e.add(std::abs(obs.step(rec.u.row(k).transpose(), rec.y.row(k).transpose())(0)) > rec.threshold,
            {active[std::size_t(k)]});
    CHECK(fast.missed == Approx(e.rates().missed_rate()).margin(1e-15));
    CHECK(fast.false_alarms == Approx(e.rates().false_rate()).margin(1e-15));
    if (recovery == 150) CHECK(e.rates().fault_free < observer_rates(model, g, paper_record(1, 11)).fault_free);
  }
  auto bad = paper_record(1, 11);
  bad.faulty[300] = 3;
  CHECK_THROWS_WITH(sfd::record_rates(model, g, bad), Catch::Contains("faulty[300]: must be 0, 1 or 2, got 3"));
}

TEST_CASE("detection objective: expected rates are the mean over many noise seeds", "[detection_objective]") {
  // The output noise never reaches the plant, so a noisy run is the noise-free
  // one plus the noise: 400 seeded runs estimate what the expectation computes.
  const auto model = sfd::nominal_model(sfd::paper::plant());
  auto other = sfd::paper::gains<double, sfd::Dynamic, sfd::Dynamic, sfd::Dynamic>();
  other.K4 *= 1.1;
  other.K2 *= 0.8;
  REQUIRE(sfd::spectral_radius(sfd::error_dynamics(model, other).A) < 0.99);
  for (const auto& g : {sfd::paper::gains<double, sfd::Dynamic, sfd::Dynamic, sfd::Dynamic>(), other}) {
    for (int type : {1, 2}) {
      CAPTURE(type);
      auto clean = paper_record(type, 1, 2000, 0.0);
      const int runs = 400;
      std::vector<double> missed, false_alarms;
      for (int s = 0; s < runs; ++s) {
        sfd::UniformNoise noise(1000 + std::uint64_t(s));
        auto noisy = clean;
        for (Eigen::Index k = 0; k < noisy.y.size(); ++k) noisy.y(k) += noise(-0.01, 0.01);
        const auto r = sfd::record_rates(model, g, noisy);
        missed.push_back(r.missed);
        false_alarms.push_back(r.false_alarms);
      }
      clean.output_noise = {0.01};
      const auto expected = sfd::record_rates(model, g, clean);
      for (const auto& [sample, value] : {std::pair{missed, expected.missed}, {false_alarms, expected.false_alarms}}) {
        double mean = 0, square = 0;
        for (double v : sample) mean += v / runs;
        for (double v : sample) square += (v - mean) * (v - mean) / (runs - 1);
        const double se = std::sqrt(square / runs);
        CAPTURE(mean, value, se);
        CHECK(se > 0);
        CHECK(std::abs(mean - value) <= 4 * se + 2e-4);
      }
    }
  }
}

TEST_CASE("detection objective: a target false rate sets each design's threshold", "[detection_objective]") {
  const auto model = sfd::nominal_model(sfd::paper::plant());
  const auto g = sfd::paper::gains<double, sfd::Dynamic, sfd::Dynamic, sfd::Dynamic>();
  // Counted: r_t is the empirical quantile of the fault-free |r|, computed here by the observer.
  auto noisy = paper_record(2, 9);
  noisy.false_rate = 0.05;
  noisy.threshold = 0;  // not used
  const auto counted = sfd::record_rates(model, g, noisy);
  {
    DynObserver obs(model.Al, model.B, model.C, g);
    std::vector<double> fault_free;
    for (Eigen::Index k = 0; k < noisy.y.size(); ++k) {
      const double m = std::abs(obs.step(noisy.u.row(k).transpose(), noisy.y.row(k).transpose())(0));
      if (k >= noisy.transient && !noisy.faulty[std::size_t(k)]) fault_free.push_back(m);
    }
    CHECK(counted.threshold == Approx(sfd::threshold_for_false_rate(fault_free, 0.05)).margin(1e-12));
    auto fixed = noisy;
    fixed.false_rate.reset();
    fixed.threshold = counted.threshold * (1 + 1e-12);  // the quantile sample itself is no alarm, in either rounding
    const auto slow = observer_rates(model, g, fixed);
    CHECK(counted.missed == Approx(slow.missed_rate()).margin(1e-15));
    CHECK(counted.false_alarms == Approx(slow.false_rate()).margin(1e-15));
    CHECK(counted.false_alarms <= 0.05);
  }
  // Expected: the false rate is the target, and the threshold is right in the
  // mean over 400 noise seeds.
  for (double rate : {0.02, 0.1}) {
    CAPTURE(rate);
    auto clean = paper_record(1, 1, 2000, 0.0);
    clean.output_noise = {0.01};
    clean.false_rate = rate;
    const auto expected = sfd::record_rates(model, g, clean);
    CHECK(expected.false_alarms == Approx(rate).margin(1e-10));
    CHECK(expected.threshold > 0.01);
    auto fixed = clean;
    fixed.output_noise.clear();
    fixed.false_rate.reset();
    fixed.threshold = expected.threshold;
    double mean_false = 0, mean_missed = 0;
    const int runs = 400;
    for (int s = 0; s < runs; ++s) {
      sfd::UniformNoise noise(5000 + std::uint64_t(s));
      auto run = fixed;
      for (Eigen::Index k = 0; k < run.y.size(); ++k) run.y(k) += noise(-0.01, 0.01);
      const auto r = sfd::record_rates(model, g, run);
      mean_false += r.false_alarms / runs;
      mean_missed += r.missed / runs;
    }
    // Standard errors over seeds are below 1e-3 here (about ±0.5 points a seed).
    CHECK(mean_false == Approx(rate).margin(2e-3));
    CHECK(mean_missed == Approx(expected.missed).margin(2e-3));
  }
  // Calibration runs: r_t is where their pooled fault-free samples alarm at the rate.
  for (bool expected : {false, true}) {
    CAPTURE(expected);
    auto run = paper_record(1, 3, 2000, expected ? 0.0 : 0.01);
    auto quiet = paper_record(0, 4, 2000, expected ? 0.0 : 0.01);  // type 0: no fault
    auto quiet2 = paper_record(0, 5, 2000, expected ? 0.0 : 0.01);
    if (expected) run.output_noise = quiet.output_noise = quiet2.output_noise = {0.01};
    REQUIRE(std::count(quiet.faulty.begin(), quiet.faulty.end(), 1) == 0);
    run.false_rate = 0.05;
    run.calibration = {quiet, quiet2};
    const auto with = sfd::record_rates(model, g, run);
    const Eigen::Index K = quiet.y.size();
    if (!expected) {
      // Counted: the quantile of the pooled |r|, from the observer run by run.
      std::vector<double> pooled;
      for (const auto* q : {&quiet, &quiet2}) {
        DynObserver obs(model.Al, model.B, model.C, g);
        for (Eigen::Index k = 0; k < K; ++k) {
          const double m = std::abs(obs.step(q->u.row(k).transpose(), q->y.row(k).transpose())(0));
          if (k >= q->transient) pooled.push_back(m);
        }
      }
      CHECK(with.threshold == Approx(sfd::threshold_for_false_rate(pooled, 0.05)).margin(1e-12));
    } else {
      // Expected: the mean false rate over both runs' samples is the target.
      auto fixed_quiet = quiet, fixed_quiet2 = quiet2;
      fixed_quiet.threshold = fixed_quiet2.threshold = with.threshold;
      const double mean = (sfd::record_rates(model, g, fixed_quiet).false_alarms +
                           sfd::record_rates(model, g, fixed_quiet2).false_alarms) / 2;
      CHECK(mean == Approx(0.05).margin(1e-10));
      // A record without faults: its missed rate is 0 for the objective, and says it counted nothing.
      const auto none = sfd::record_rates(model, g, fixed_quiet);
      CHECK(none.faulty == 0);
      CHECK(none.missed == 0);
      CHECK(none.fault_free == double(quiet.y.size() - quiet.transient));
    }
    auto fixed = run;
    fixed.false_rate.reset();
    fixed.calibration.clear();
    fixed.threshold = with.threshold * (1 + 1e-12);
    const auto at = sfd::record_rates(model, g, fixed);
    CHECK(with.missed == Approx(at.missed).margin(1e-9));
    CHECK(with.false_alarms == Approx(at.false_alarms).margin(1e-9));
  }
  // The rule's inputs are checked.
  auto bad = paper_record(1, 1, 700);
  bad.false_rate = 1.0;
  CHECK_THROWS_WITH(sfd::record_rates(model, g, bad), "record.false_rate: must lie in [0, 1), got 1");
  bad.false_rate = 0.1;
  std::fill(bad.faulty.begin(), bad.faulty.end(), 1);
  CHECK_THROWS_WITH(sfd::record_rates(model, g, bad),
                    "record.false_rate: needs fault-free samples to set the threshold on, there are none");
}

TEST_CASE("detection objective: scoring allocates nothing once the scratch has grown, and agrees with record_rates",
          "[detection_objective]") {
  const auto model = sfd::nominal_model(sfd::paper::plant());
  const auto gains = sfd::paper::gains<double, sfd::Dynamic, sfd::Dynamic, sfd::Dynamic>();
  const auto kernel = sfd::residual_kernel(model.Al, model.C, gains);
  auto expected = paper_record(1, 1, 2000, 0.0);
  expected.output_noise = {0.01};
  expected.false_rate = 0.05;
  expected.calibration = {paper_record(0, 1, 2000, 0.0)};
  expected.calibration[0].output_noise = {0.01};
  auto counted = paper_record(2, 1);
  counted.false_rate = 0.05;
  for (const auto* rec : {&expected, &counted}) {
    const std::vector<sfd::DetectionRecord> records{*rec};
    const sfd::DetectionObjective objective(model, records);
    std::vector<sfd::RecordRates> first;
    const double grown = objective.evaluate(kernel, 0.04, &first);  // grows this thread's scratch
    Eigen::internal::set_is_malloc_allowed(false);
    const double again = objective.evaluate(kernel, 0.04);  // the noise distribution is built again
    Eigen::internal::set_is_malloc_allowed(true);
    CHECK(again == grown);
    // Hard counts equal the evaluation's rates of the same gains.
    std::vector<sfd::RecordRates> hard;
    const double points = objective(gains, 0, &hard);
    const auto rates = sfd::record_rates(model, gains, *rec);
    REQUIRE(hard.size() == 1);
    CHECK(hard[0].missed == rates.missed);
    CHECK(hard[0].false_alarms == rates.false_alarms);
    CHECK(hard[0].threshold == rates.threshold);
    CHECK(points == Approx(100 * (rates.missed + rates.false_alarms)).epsilon(1e-14));
  }
  const std::vector<sfd::DetectionRecord> none;
  CHECK_THROWS_WITH(sfd::DetectionObjective(model, none), "training: no training record");
}


TEST_CASE("detection objective: from the poles and K1's zeros alone, the numbers of the gains",
          "[detection_objective][pole_zero_residual]") {
  const auto model = sfd::nominal_model(sfd::paper::plant());
  const auto gains = sfd::paper::gains<double, sfd::Dynamic, sfd::Dynamic, sfd::Dynamic>();
  const auto kernel = sfd::residual_kernel(model.Al, model.C, gains);
  const auto filter = sfd::PoleZeroFilter::of(sfd::eigenvalues(gains.K1), sfd::eigenvalues(kernel.Phi));
  // Each threshold rule: fixed, a target false rate counted, and expected over the noise with calibration.
  auto fixed = paper_record(1, 3);
  auto counted = paper_record(2, 1);
  counted.false_rate = 0.05;
  auto expected = paper_record(1, 1, 2000, 0.0);
  expected.output_noise = {0.01};
  expected.false_rate = 0.05;
  expected.calibration = {paper_record(0, 1, 2000, 0.0)};
  expected.calibration[0].output_noise = {0.01};
  const std::vector<sfd::DetectionRecord> records{fixed, counted, expected};
  const sfd::DetectionObjective objective(model, records);
  for (double soft : {0.0, 0.04}) {
    CAPTURE(soft);
    std::vector<sfd::RecordRates> by_gains, by_poles;
    const double a = objective.evaluate(kernel, soft, &by_gains);
    const double b = objective.evaluate(filter, soft, &by_poles);
    // Hard counts may differ only where a sample sits within rounding of r_t; none does here.
    CHECK(b == Approx(a).epsilon(1e-9));
    for (std::size_t i = 0; i < records.size(); ++i) {
      CHECK(by_poles[i].threshold == Approx(by_gains[i].threshold).epsilon(1e-9));
      CHECK(by_poles[i].missed == Approx(by_gains[i].missed).margin(1e-9));
      CHECK(by_poles[i].false_alarms == Approx(by_gains[i].false_alarms).margin(1e-9));
    }
  }
  objective.evaluate(filter, 0.04);  // grows this thread's scratch
  Eigen::internal::set_is_malloc_allowed(false);
  const double again = objective.evaluate(filter, 0.04);
  Eigen::internal::set_is_malloc_allowed(true);
  CHECK(again == objective.evaluate(filter, 0.04));
}
