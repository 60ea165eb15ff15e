#include "sfd/design/detection_design.hpp"

#include <catch2/catch.hpp>

#include "sfd/alarms.hpp"
#include "sfd/observer.hpp"
#include "sfd/paper_example.hpp"
#include "sfd/plant_simulator.hpp"
#include "../test_support.hpp"

using sfd::MatrixXd;
using sfd::VectorXd;
using sfd::design::DetectionOptions;
using sfd::DetectionRecord;
using sfd::design::DesignStatus;

using sfd::test::observer_rates;
using sfd::test::paper_record;

namespace {

DetectionOptions quick_options() {
  DetectionOptions o;
  o.frequencies = {20.0, 6.0};
  o.starts = 2;
  o.max_evaluations = 150;
  o.softness = {0.15, 0.04};
  o.refine_softness = {0.04};
  o.free_zero_starts = {0.13};
  return o;
}

}  // namespace

TEST_CASE("detection: a short design beats the paper gains on its training runs and reports what it did", "[detection][design]") {
  const auto model = sfd::nominal_model(sfd::paper::plant());
  const std::vector<DetectionRecord> training{paper_record(1, 101), paper_record(2, 101)};
  auto o = quick_options();
  o.threads = 2;
  const auto r = sfd::design::design_for_detection(model, 0.01, training, o);
  CAPTURE(r.message, r.objective);
  REQUIRE(r.gains.K4.size() == 4);
  CHECK(r.spectral_radius <= o.rho_max * (1 + 1e-9));
  CHECK(r.evaluations > 0);
  REQUIRE(r.training.size() == 2);
  // The reported figures are the hard rates of the returned gains, recomputed independently.
  double sum = 0;
  for (std::size_t i = 0; i < 2; ++i) {
    const auto slow = observer_rates(model, r.gains, training[i]);
    CHECK(r.training[i].missed == Approx(slow.missed_rate()).margin(1e-12));
    CHECK(r.training[i].false_alarms == Approx(slow.false_rate()).margin(1e-12));
    sum += slow.missed_rate() + slow.false_rate();
  }
  CHECK(r.objective == Approx(100 * sum / 2));
  // Better than the paper's gains on the training data, even with this small budget.
  const auto paper = sfd::paper::gains<double, sfd::Dynamic, sfd::Dynamic, sfd::Dynamic>();
  double paper_sum = 0;
  for (const auto& rec : training) {
    const auto s = observer_rates(model, paper, rec);
    paper_sum += s.missed_rate() + s.false_rate();
  }
  CHECK(r.objective < 100 * paper_sum / 2);
  CHECK(r.notch_frequencies.size() == std::size_t(2 + r.free_pairs_added));
  CHECK(r.gains.K1.rows() == 4 + 2 * r.free_pairs_added);
  CHECK(r.ratio >= 1 - 1e-6);  // J never beats J*
}

TEST_CASE("detection: a design trained on the expected rates beats the paper gains on them", "[detection][design]") {
  const auto model = sfd::nominal_model(sfd::paper::plant());
  std::vector<DetectionRecord> training{paper_record(1, 1, 2000, 0.0), paper_record(2, 1, 2000, 0.0)};
  for (auto& rec : training) rec.output_noise = {0.01};
  auto o = quick_options();
  o.threads = 2;
  const auto r = sfd::design::design_for_detection(model, 0.01, training, o);
  CAPTURE(r.message, r.objective);
  REQUIRE(r.gains.K4.size() == 4);
  REQUIRE(r.training.size() == 2);
  double sum = 0, paper_sum = 0;
  const auto paper = sfd::paper::gains<double, sfd::Dynamic, sfd::Dynamic, sfd::Dynamic>();
  for (std::size_t i = 0; i < 2; ++i) {
    const auto e = sfd::record_rates(model, r.gains, training[i]);
    CHECK(r.training[i].missed == Approx(e.missed).margin(1e-12));
    CHECK(r.training[i].false_alarms == Approx(e.false_alarms).margin(1e-12));
    sum += e.missed + e.false_alarms;
    const auto p = sfd::record_rates(model, paper, training[i]);
    paper_sum += p.missed + p.false_alarms;
  }
  CHECK(r.objective == Approx(100 * sum / 2));
  CHECK(r.objective < 100 * paper_sum / 2);
  CHECK(r.spectral_radius <= o.rho_max * (1 + 1e-9));

  // At a target false rate instead, the design's false rate is the target and
  // it misses less than the paper's gains at their own r_t for that rate.
  for (auto& rec : training) rec.false_rate = 0.05;
  const auto at_rate = sfd::design::design_for_detection(model, 0.01, training, o);
  REQUIRE(at_rate.training.size() == 2);
  for (std::size_t i = 0; i < 2; ++i) {
    CHECK(at_rate.training[i].false_alarms == Approx(0.05).margin(1e-10));
    const auto p = sfd::record_rates(model, paper, training[i]);
    CHECK(p.false_alarms == Approx(0.05).margin(1e-10));
    CHECK(at_rate.training[i].missed < p.missed);
  }
}

TEST_CASE("detection: the result does not depend on the number of threads", "[detection][design]") {
  const auto model = sfd::nominal_model(sfd::paper::plant());
  const std::vector<DetectionRecord> training{paper_record(1, 102, 1200)};
  auto o = quick_options();
  o.free_zero_pairs = 0;
  o.threads = 1;
  const auto one = sfd::design::design_for_detection(model, 0.01, training, o);
  o.threads = 2;
  const auto two = sfd::design::design_for_detection(model, 0.01, training, o);
  CHECK(one.objective == two.objective);
  CHECK(one.best_start == two.best_start);
  CHECK((one.gains.K2 - two.gains.K2).cwiseAbs().maxCoeff() == 0.0);
}

TEST_CASE("detection: bad records and options are refused, a stop is reported", "[detection][errors]") {
  const auto model = sfd::nominal_model(sfd::paper::plant());
  const auto good = paper_record(1, 5, 700);  // the actuator fault is on from k = 400
  const auto o = quick_options();
  CHECK_THROWS_WITH(sfd::design::design_for_detection(model, 0.01, {}, o), "training: no training record");
  auto bad = good;
  bad.threshold = 0;
  CHECK_THROWS_WITH(sfd::design::design_for_detection(model, 0.01, {bad}, o),
                    "training[0].threshold: must be finite and > 0, got 0");
  bad = good;
  bad.faulty.pop_back();
  CHECK_THROWS_WITH(sfd::design::design_for_detection(model, 0.01, {bad}, o),
                    "training[0].faulty: has 699 entries for 700 samples");
  bad = good;
  bad.y(17) = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(sfd::design::design_for_detection(model, 0.01, {bad}, o),
                    Catch::StartsWith("training[0].y: entry (17,0) is not finite"));
  bad = good;
  std::fill(bad.faulty.begin(), bad.faulty.end(), 0);
  CHECK_THROWS_WITH(sfd::design::design_for_detection(model, 0.01, {bad}, o),
                    "training: needs faulty and fault-free samples (has 0 and 500)");
  auto wrong = o;
  wrong.softness = {0.1, -1};
  CHECK_THROWS_WITH(sfd::design::design_for_detection(model, 0.01, {good}, wrong),
                    "softness: every stage must be finite and > 0, got -1");
  bad = good;
  bad.output_noise = {0.01, -1};
  CHECK_THROWS_WITH(sfd::design::design_for_detection(model, 0.01, {bad}, o),
                    "training[0].output_noise: must be finite and >= 0, got -1");
  wrong = o;
  wrong.free_zero_starts = {1.5};
  CHECK_THROWS_AS(sfd::design::design_for_detection(model, 0.01, {good}, wrong), sfd::Error);

  std::atomic<bool> stop{true};
  auto stopped = o;
  stopped.stop = &stop;
  const auto r = sfd::design::design_for_detection(model, 0.01, {good}, stopped);
  CHECK(r.status == DesignStatus::ForcedStop);
  CHECK(r.gains.K4.size() == 0);
}

TEST_CASE("detection: the gradient search and COBYLA both beat the paper gains, the gradient one in fewer evaluations",
          "[detection][design][gradient]") {
  const auto model = sfd::nominal_model(sfd::paper::plant());
  std::vector<DetectionRecord> training{paper_record(1, 1, 2000, 0.0), paper_record(2, 1, 2000, 0.0)};
  for (auto& rec : training) rec.output_noise = {0.01};
  const auto paper = sfd::paper::gains<double, sfd::Dynamic, sfd::Dynamic, sfd::Dynamic>();
  const double paper_points = sfd::DetectionObjective(model, training)(paper, 0);
  auto o = quick_options();
  o.free_zero_pairs = 0;
  o.threads = 2;
  o.search = sfd::design::DetectionSearchMethod::Gradient;
  const auto gradient = sfd::design::design_for_detection(model, 0.01, training, o);
  o.search = sfd::design::DetectionSearchMethod::Cobyla;
  const auto cobyla = sfd::design::design_for_detection(model, 0.01, training, o);
  CAPTURE(paper_points, gradient.objective, cobyla.objective, gradient.evaluations, cobyla.evaluations);
  CHECK(gradient.objective < paper_points);
  CHECK(cobyla.objective < paper_points);
  CHECK(gradient.evaluations < cobyla.evaluations);  // the option is followed: two different searches
  CHECK(gradient.status == sfd::design::DesignStatus::Converged);

  // A stop during the gradient search keeps the best design so far.
  std::atomic<bool> stop{false};
  o.search = sfd::design::DetectionSearchMethod::Gradient;
  o.starts = 6;
  o.threads = 1;
  o.stop = &stop;
  int done = 0;
  o.progress = [&](const sfd::design::DetectionProgress& p) {
    done = std::max(done, p.starts_done);
    if (p.starts_done >= 1) stop = true;
  };
  const auto stopped = sfd::design::design_for_detection(model, 0.01, training, o);
  CHECK(stopped.status == sfd::design::DesignStatus::ForcedStop);
  CHECK(done == 1);  // one thread: no start begins after the stop
  REQUIRE(stopped.gains.K4.size() == 4);
  CHECK(stopped.objective < paper_points);
}
