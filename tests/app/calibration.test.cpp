#include "sfd_app/calibration.hpp"

#include <cmath>
#include <fstream>

#include <catch2/catch.hpp>

#include "../test_support.hpp"

#include "sfd_app/csv.hpp"
#include "sfd_app/fingerprint.hpp"
#include "sfd_app/recorded.hpp"
#include "sfd_app/simulation.hpp"

namespace {

using sfd::test::paper_json;

/// The paper's plant run fault-free for `samples` samples, written as a log; a
/// sensor fault from `fault_from` on, if given.
std::filesystem::path healthy_log(sfd::app::Config& c, const std::string& name, int samples, std::uint64_t seed,
                                  int fault_from = -1) {
  c.samples = samples;
  sfd::app::Scenario sc = c.scenarios[0];
  for (auto& f : sc.faults) f.clear();
  if (fault_from >= 0) sc.faults[1] = {{fault_from, samples - 1, -0.4, -0.4}};
  const auto path = sfd::test::scratch(name);
  sfd::app::simulate_to_file(c, sc, seed, 5, path, false);
  return path;
}

}  // namespace

TEST_CASE("calibration on a fault-free log: the rule's r_t on each observer's own residual", "[app][calibration]") {
  auto c = sfd::app::load_config(paper_json);
  const auto log = healthy_log(c, "calibration_healthy.csv", 20000, 3);
  sfd::app::CalibrationOptions o;
  o.rule = {sfd::ThresholdRule::Kind::FalseRate, 0.02};
  o.confidence = 0.9;
  o.hold_out = 0.5;
  const auto cal = sfd::app::calibrate_on_logs(c, {log}, o);
  REQUIRE(cal.observers.size() == 2);
  REQUIRE(cal.logs.size() == 1);
  CHECK(cal.logs[0].rows == 20000);
  CHECK(cal.logs[0].calibration + cal.logs[0].held_back == std::size_t(20000 - c.transient));
  // The same numbers from the residual CSV that --recorded writes, split here.
  auto ro = sfd::app::RecordedOptions{};
  ro.thresholds = {1, 1};
  ro.transient = std::size_t(c.transient);
  const auto res_path = sfd::test::scratch("calibration_res.csv");
  sfd::app::run_recorded(c, log, res_path, ro);
  const auto res = sfd::app::read_csv(res_path);
  for (std::size_t i = 0; i < 2; ++i) {
    CAPTURE(i);
    const auto& r = res.columns[res.column_index("r_" + c.observers[i].name, "test")];
    std::vector<double> first(r.begin() + c.transient, r.begin() + c.transient + std::ptrdiff_t(cal.logs[0].calibration));
    for (auto& v : first) v = std::abs(v);
    const auto want = sfd::calibrate_threshold(first, 0.02, 0.9);
    CHECK(cal.observers[i].threshold == want.threshold);
    CHECK(cal.observers[i].rate_bound <= 0.02);
    CHECK(cal.observers[i].has_held_back);
    CHECK_FALSE(sfd::app::held_back_contradicts(cal.observers[i], o));
  }
  // The thresholds file reads back for this configuration, and for no other.
  const auto file = sfd::app::thresholds_file(c, cal, o);
  const auto path = sfd::test::scratch("calibration_thresholds.json");
  std::ofstream(path) << sfd::app::thresholds_json(file).dump(2);
  const auto back = sfd::app::thresholds_from_file(c, path);
  CHECK(back == std::vector<double>{cal.observers[0].threshold, cal.observers[1].threshold});
  const auto chosen = sfd::app::log_thresholds(c, path.string(), std::nullopt, "", 1);
  CHECK(chosen.values == back);
  CHECK(chosen.source == "calibrated, " + path.string());
  auto other = c;
  other.rms_window = 10;
  CHECK_THROWS_WITH(sfd::app::thresholds_from_file(other, path), Catch::Contains("rms_window: the thresholds are for the moving RMS over 1"));
  other = c;
  other.transient = 10;
  CHECK_THROWS_WITH(sfd::app::thresholds_from_file(other, path), Catch::Contains("transient"));
  other = c;
  other.observers[1].gains.K4(0, 0) += 1e-9;
  CHECK_THROWS_WITH(sfd::app::thresholds_from_file(other, path),
                    Catch::Contains("observers.conventional: calibrated for other gains"));
  other = c;
  other.observers[0].name = "renamed";
  CHECK_THROWS_WITH(sfd::app::thresholds_from_file(other, path),
                    Catch::Contains("no threshold for observer 'renamed' (the file has: paper, conventional)"));
  other = c;
  other.plant.mu_l = 0.9;
  CHECK_THROWS_WITH(sfd::app::thresholds_from_file(other, path), Catch::Contains("another plant model"));
  std::ofstream(path) << R"({"sfd_thresholds": 1, "plant_fingerprint": "x", "sample_time": 0.01, "rms_window": 1,
    "transient": 0, "observers": [{"name": "a", "gains_fingerprint": "y", "treshold": 1}]})";
  CHECK_THROWS_WITH(sfd::app::thresholds_from_file(c, path), Catch::Contains(".json: observers[0].treshold: unknown key; did you mean 'threshold'?"));
}

TEST_CASE("calibration: a held-back part with a fault contradicts the threshold", "[app][calibration]") {
  auto c = sfd::app::load_config(paper_json);
  const auto log = healthy_log(c, "calibration_fault_late.csv", 20000, 4, 15000);
  sfd::app::CalibrationOptions o;
  o.rule = {sfd::ThresholdRule::Kind::FalseRate, 0.02};
  const auto cal = sfd::app::calibrate_on_logs(c, {log}, o);
  CHECK(sfd::app::held_back_contradicts(cal.observers[0], o));  // the paper's observer sees the sensor fault
  o.hold_out = 0;
  const auto unchecked = sfd::app::calibrate_on_logs(c, {log}, o);
  CHECK_FALSE(unchecked.observers[0].has_held_back);
  CHECK_FALSE(sfd::app::held_back_contradicts(unchecked.observers[0], o));
}

TEST_CASE("calibration: options and logs out of range are refused", "[app][calibration][errors]") {
  auto c = sfd::app::load_config(paper_json);
  const auto log = healthy_log(c, "calibration_short.csv", 300, 5);
  sfd::app::CalibrationOptions o;
  o.rule = {sfd::ThresholdRule::Kind::FalseRate, 0.0001};
  CHECK_THROWS_WITH(sfd::app::calibrate_on_logs(c, {log}, o), Catch::Contains("observer 'paper'") &&
                                                                 Catch::Contains("too few to show a false rate"));
  o.rule = {sfd::ThresholdRule::Kind::Fixed, 1};
  CHECK_THROWS_WITH(sfd::app::calibrate_on_logs(c, {log}, o), Catch::Contains("needs no calibration"));
  o.rule = {sfd::ThresholdRule::Kind::FalseRate, 0.02};
  o.hold_out = 1;
  CHECK_THROWS_WITH(sfd::app::calibrate_on_logs(c, {log}, o), Catch::Contains("--hold-out"));
  o.hold_out = 0.5;
  CHECK_THROWS_WITH(sfd::app::calibrate_on_logs(c, {}, o), Catch::Contains("at least one"));
  c.transient = 300;
  CHECK_THROWS_WITH(sfd::app::calibrate_on_logs(c, {log}, o), Catch::Contains("none after the configuration's transient"));
  c.transient = 0;
  o.max_samples = 100;
  CHECK_THROWS_WITH(sfd::app::calibrate_on_logs(c, {log}, o), Catch::Contains("calibrate on fewer rows"));
}

TEST_CASE("gains fix their observer's mu_l: a fitted mu_l gives way, a stated one conflicts", "[app][config]") {
  const auto dir = sfd::test::scratch("mu_l_gains");
  std::filesystem::create_directories(dir);
  auto fitted = sfd::app::load_config(std::filesystem::path(SFD_SOURCE_DIR) / "examples" / "dead_zone.json");
  REQUIRE(fitted.mu_l_fitted);
  const double fit = fitted.plant.mu_l;
  // Gains designed where the fit gave another value (another input, say).
  auto designed = fitted;
  designed.plant.mu_l = fit * 1.0001;
  auto record = sfd::app::gains_record(designed.observers[0].gains, designed);
  CHECK(record["mu_l"].get<double>() == designed.plant.mu_l);
  CHECK(record["mu_l_from"].get<std::string>().find("fitted on samples") == 0);
  std::ofstream(dir / "g.json") << record.dump();
  sfd::app::add_observer_from_file(fitted, "stored", dir / "g.json");
  CHECK(fitted.plant.mu_l == designed.plant.mu_l);
  const auto note = sfd::app::mu_l_note(fitted);
  CHECK(note.find("warning: mu_l = ") == 0);
  char values[64];
  std::snprintf(values, sizeof values, "%.10g", fit);
  CHECK(note.find(values) != std::string::npos);
  // Written again, the gains say where their mu_l came from.
  CHECK(sfd::app::gains_record(fitted.observers[0].gains, fitted)["mu_l_from"] == "the gains file " + (dir / "g.json").string());
  // A second gains file with yet another mu_l conflicts.
  designed.plant.mu_l = fit * 1.0002;
  std::ofstream(dir / "h.json") << sfd::app::gains_record(designed.observers[0].gains, designed).dump();
  CHECK_THROWS_WITH(sfd::app::add_observer_from_file(fitted, "other", dir / "h.json"),
                    Catch::Contains("mu_l: the gains were designed with mu_l = ") &&
                        Catch::Contains("from the gains file"));
  // A mu_l the configuration states is not overridden.
  auto stated = sfd::app::load_config(paper_json);
  designed = stated;
  designed.plant.mu_l = 0.9;
  std::ofstream(dir / "p.json") << sfd::app::gains_record(designed.observers[0].gains, designed).dump();
  CHECK_THROWS_WITH(sfd::app::add_observer_from_file(stated, "p", dir / "p.json"),
                    Catch::Contains("mu_l = 0.9, the configuration's is 1 (given as plant.mu_l)"));
}
