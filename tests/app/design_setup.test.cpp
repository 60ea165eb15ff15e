#include "sfd_app/design_setup.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <catch2/catch.hpp>

#include "../test_support.hpp"
#include "sfd/zero_assignment.hpp"
#include "sfd_app/design_report.hpp"

using sfd::test::paper_json;

namespace {

bool mentions(const std::vector<std::string>& warnings, const std::string& text) {
  return std::any_of(warnings.begin(), warnings.end(), [&](const std::string& w) { return w.find(text) != w.npos; });
}

}  // namespace

TEST_CASE("design setup: identification finds the paper's disturbances and calls no peak noise",
          "[design_setup][identification]") {
  const auto c = sfd::app::load_config(paper_json);
  const auto seen = sfd::app::identify(c, "conventional", 2, {0, 1});
  REQUIRE(seen.frequencies.size() == 2);
  std::vector<double> w = seen.frequencies;
  std::sort(w.begin(), w.end());
  CHECK(w[0] == Approx(6.0).epsilon(1e-3));
  CHECK(w[1] == Approx(20.0).epsilon(1e-3));
  CHECK(mentions(seen.warnings, "is the frequency of input 'u'"));  // the test input is a 6 rad/s sine
  CHECK_FALSE(mentions(seen.warnings, "times above the median"));
}

TEST_CASE("design setup: a long run is identified over the window after its transient, no more",
          "[design_setup][identification]") {
  auto c = sfd::app::load_config(paper_json);
  const auto whole = sfd::app::identify(c, "conventional", 2, {0, 1});
  CHECK(whole.first == c.transient);
  CHECK(whole.last == c.samples);  // a short run: every sample after the transient
  CHECK(whole.spectrum.omega.size() == std::size_t((c.samples - c.transient) / 2 + 1));
  c.samples = sfd::app::identification_window + c.transient + 5000;
  const auto seen = sfd::app::identify(c, "conventional", 2, {0, 1});
  CHECK(seen.first == c.transient);
  CHECK(seen.last == c.transient + sfd::app::identification_window);
  CHECK(seen.spectrum.omega.size() == std::size_t(sfd::app::identification_window / 2 + 1));
  std::vector<double> w = seen.frequencies;
  std::sort(w.begin(), w.end());
  REQUIRE(w.size() == 2);
  CHECK(w[0] == Approx(6.0).epsilon(1e-5));  // the longer window resolves them finer
  CHECK(w[1] == Approx(20.0).epsilon(1e-5));
}

TEST_CASE("design setup: peaks of the noise floor are identified with a warning that says so",
          "[design_setup][identification]") {
  auto c = sfd::app::load_config(paper_json);
  for (auto& d : c.disturbances)  // the 20 rad/s sines down to a trace: below the output noise
    if (d.signal.kind == sfd::app::Signal::Kind::Sine) d.signal.amplitude *= 1e-4;
  const sfd::FrequencyBand fault_band{0, 1};
  const auto seen = sfd::app::identify(c, "conventional", 8, fault_band);
  REQUIRE(seen.peaks.size() == 8);
  // The median of the spectrum outside the fault band, sorted in full.
  std::vector<double> floor;
  for (std::size_t k = 0; k < seen.spectrum.omega.size(); ++k)
    if (!fault_band.contains(seen.spectrum.omega[k])) floor.push_back(seen.spectrum.amplitude[k]);
  std::sort(floor.begin(), floor.end());
  const double median = floor[floor.size() / 2];
  int weak = 0;
  for (const auto& p : seen.peaks) {
    char omega[48];
    std::snprintf(omega, sizeof omega, "%.4f rad/s stands only", p.omega);
    CAPTURE(p.omega, p.amplitude, median);
    CHECK(mentions(seen.warnings, omega) == (p.amplitude < 10 * median));
    weak += p.amplitude < 10 * median;
  }
  CHECK(weak > 0);  // with 8 peaks asked, some are the noise's
  CHECK(weak < 8);  // the backlash's response to the 6 rad/s input stands out
}

TEST_CASE("design setup: with two outputs identification finds a disturbance that only the second sensor sees",
          "[design_setup][identification][multi_output]") {
  auto c = sfd::app::load_config(std::filesystem::path(SFD_SOURCE_DIR) / "examples" / "two_encoder_drive.json");
  // The load encoder's noise channel becomes a 25 rad/s vibration of that sensor: it
  // enters the second output only, and no state.
  const Eigen::Index j = 3;
  REQUIRE(c.disturbances[std::size_t(j)].name == "load_encoder_noise");
  REQUIRE(c.plant.E.col(j).isZero());
  REQUIRE(c.plant.Dd(0, j) == 0);
  REQUIRE(c.plant.Dd(1, j) != 0);
  auto& s = c.disturbances[std::size_t(j)].signal;
  s = sfd::app::Signal{};
  s.kind = sfd::app::Signal::Kind::Sine;
  s.amplitude = 0.01;
  s.frequency = 25.0;
  // The two largest peaks: the 3 rad/s test input (through the play) and the vibration,
  // at its amplitude (the residual of L = 0 passes a sensor's disturbance unchanged).
  const auto seen = sfd::app::identify(c, "conventional", 2, {0, 1});
  REQUIRE(seen.peaks.size() == 2);
  CAPTURE(seen.peaks[0].omega, seen.peaks[1].omega);
  CHECK(seen.peaks[0].omega == Approx(3.0).epsilon(1e-3));
  CHECK(seen.peaks[1].omega == Approx(25.0).epsilon(1e-4));
  CHECK(seen.peaks[1].amplitude == Approx(0.01).epsilon(1e-3));
}

TEST_CASE("design setup: the two-output detection design beats the J design's rates on training and unseen runs",
          "[design_setup][detection][multi_output]") {
  auto c = sfd::app::load_config(std::filesystem::path(SFD_SOURCE_DIR) / "examples" / "two_encoder_drive.json");
  REQUIRE(c.plant.C2.rows() == 2);
  std::string why;
  auto noise_free = c;
  CHECK_FALSE(sfd::app::output_noise_only(noise_free, &why));
  CHECK(why.find("several outputs") != std::string::npos);
  const auto training = sfd::app::training_set(c, true, {101}, 1, 0);
  CHECK(training.expectation_refused == why);  // expected training asked for, seeds used
  REQUIRE(training.records.size() == 2);
  CHECK(training.records[0].y.cols() == 2);

  sfd::app::DesignArguments args;
  auto jo = sfd::app::design_options(c, args);
  jo.starts = 2;
  const auto model = sfd::nominal_model(c.plant);
  const auto j = sfd::design::design_observer(model, c.sample_time, jo);
  REQUIRE(j.gains.K4.size() > 0);
  args.free_zero_pairs = 1;
  auto o = sfd::app::detection_options(jo, j.frequencies, args);
  o.starts = 1;
  o.start_gains = {j.gains};
  const auto det = sfd::design::design_for_detection(model, c.sample_time, training.records, o);
  REQUIRE(det.gains.K4.size() > 0);
  CHECK(std::isfinite(det.index.J));
  CHECK(det.spectral_radius <= jo.rho_max);

  // Training: no worse than the J design, which was one of the starts; and the
  // rates it reports, counted again by the observer step by step.
  const sfd::DetectionObjective objective(model, training.records);
  CHECK(det.objective == Approx(objective(det.gains, 0)).epsilon(1e-12));
  CHECK(det.objective < objective(j.gains, 0));
  for (std::size_t i = 0; i < training.records.size(); ++i) {
    const auto& rec = training.records[i];
    auto norms = [&](const sfd::DetectionRecord& r) {
      sfd::DynamicObserver<> obs(model.Al, model.B, model.C, det.gains);
      std::vector<double> out;
      for (Eigen::Index k = 0; k < r.y.rows(); ++k) out.push_back(obs.step(r.u.row(k).transpose(), r.y.row(k).transpose()).norm());
      return out;
    };
    std::vector<double> fault_free;
    const auto cal = norms(rec.calibration.at(0));
    for (std::size_t k = std::size_t(rec.calibration[0].transient); k < cal.size(); ++k) fault_free.push_back(cal[k]);
    const double rt = sfd::threshold_for_false_rate(fault_free, *rec.false_rate);
    const auto own = norms(rec);
    double missed = 0, false_alarms = 0, faulty = 0, clean = 0;
    for (std::size_t k = std::size_t(rec.transient); k < own.size(); ++k) {
      if (rec.faulty[k] == 2) continue;
      (rec.faulty[k] ? faulty : clean) += 1;
      (rec.faulty[k] ? missed : false_alarms) += rec.faulty[k] ? own[k] <= rt : own[k] > rt;
    }
    CAPTURE(i);
    CHECK(det.training[i].threshold == Approx(rt).epsilon(1e-12));
    CHECK(det.training[i].missed == Approx(missed / faulty).margin(1e-12));
    CHECK(det.training[i].false_alarms == Approx(false_alarms / clean).margin(1e-12));
  }

  // Unseen: other noise seeds, and the faults moved with other disturbance phases.
  auto eval = c;
  eval.observers = {{"J", j.gains}, {"detection", det.gains}};
  const auto ev = sfd::app::evaluate_observers(eval, {1, 2, 3, 4, 5}, 150, 0);
  CAPTURE(sfd::app::rate_sum(ev.seen, 0), sfd::app::rate_sum(ev.seen, 1), sfd::app::rate_sum(ev.unseen, 0), sfd::app::rate_sum(ev.unseen, 1));
  CHECK(sfd::app::rate_sum(ev.seen, 1) < 0.8 * sfd::app::rate_sum(ev.seen, 0));
  CHECK(sfd::app::rate_sum(ev.unseen, 1) < 0.8 * sfd::app::rate_sum(ev.unseen, 0));
}

TEST_CASE("design setup: the two-output detection design refuses COBYLA and wrong start gains", "[design_setup][multi_output]") {
  const auto c = sfd::app::load_config(std::filesystem::path(SFD_SOURCE_DIR) / "examples" / "two_encoder_drive.json");
  const auto training = sfd::app::training_set(c, false, {101}, 1, 0);
  const auto model = sfd::nominal_model(c.plant);
  sfd::design::DetectionOptions o;
  o.frequencies = c.design.frequencies;
  o.fault_band = c.design.fault_band;
  o.starts = 1;
  o.notches = sfd::design::NotchReach::OneCombination;  // sfd-design's default for the detection design
  o.search = sfd::design::DetectionSearchMethod::Cobyla;
  CHECK_THROWS_WITH(sfd::design::design_for_detection(model, c.sample_time, training.records, o),
                    Catch::Contains("search: COBYLA searches one output's poles"));
  o.search = sfd::design::DetectionSearchMethod::Gradient;
  sfd::DynamicGains g;
  g.K1 = sfd::zero_assignment_K1(o.frequencies, c.sample_time);
  g.K2 = sfd::MatrixXd::Zero(g.K1.rows(), 2);
  g.K3 = sfd::MatrixXd::Zero(5, g.K1.rows());
  g.K4 = sfd::MatrixXd::Zero(5, 1);
  o.start_gains = {g};
  CHECK_THROWS_WITH(sfd::design::design_for_detection(model, c.sample_time, training.records, o),
                    Catch::Contains("start_gains[0].K4: expected a 5x2 matrix"));
  g.K4 = sfd::MatrixXd::Zero(5, 2);
  o.start_gains = {g};  // K2 = K4 = 0 leaves K1's zeros on the unit circle as poles: rho = 1
  CHECK_THROWS_WITH(sfd::design::design_for_detection(model, c.sample_time, training.records, o),
                    Catch::Contains("start_gains[0]: rho(A~) exceeds rho_max"));
}

TEST_CASE("design setup: peaks at harmonics of a sine input are named as such, every one and only those",
          "[design_setup][identification]") {
  // The stage's hysteresis turns its 2 rad/s test motion into odd harmonics.
  const auto c = sfd::app::load_config(std::filesystem::path(SFD_SOURCE_DIR) / "examples" / "hysteresis.json");
  const auto seen = sfd::app::identify(c, "conventional", 8, {0, 0.5});
  REQUIRE(seen.peaks.size() == 8);
  const double bin = seen.spectrum.omega[1] - seen.spectrum.omega[0];
  const double input = c.inputs.front().signal.frequency;
  int harmonics = 0;
  for (const auto& p : seen.peaks) {
    int k = 0;  // the order, found by trying each
    for (int j = 1; j <= 9 && k == 0; ++j)
      if (std::abs(p.omega - j * input) <= bin) k = j;
    char text[64];
    if (k > 1) std::snprintf(text, sizeof text, "%.4f rad/s is harmonic %d of input 'u'", p.omega, k);
    else std::snprintf(text, sizeof text, "%.4f rad/s is %s", p.omega, k == 1 ? "the frequency of input 'u'" : "harmonic");
    CAPTURE(p.omega, k);
    CHECK(mentions(seen.warnings, text) == (k > 0));
    harmonics += k > 1;
  }
  CHECK(harmonics > 0);
  // The disturbances themselves (30 and 12 rad/s) are no harmonic of 2 rad/s below 9 x.
  CHECK_FALSE(mentions(seen.warnings, "30.0"));
}
