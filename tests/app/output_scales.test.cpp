// Several sensors of different units (docs/method.md §5.4): with output_scales
// the observers see y_i / σ_i, and that is only a change of the residual's units.
#include <cmath>
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>

#include "../test_support.hpp"

#include "sfd/error.hpp"
#include "sfd_app/config.hpp"
#include "sfd_app/csv.hpp"
#include "sfd_app/design_setup.hpp"
#include "sfd_app/embedded_header.hpp"
#include "sfd_app/output_file.hpp"
#include "sfd_app/recorded.hpp"
#include "sfd_app/simulation.hpp"

namespace {

/// A current-driven motor: a free angle (pole at z = 1) seen by an encoder [rad], its
/// speed by a tachometer [rad/s], a dead zone; noise of very different sizes on the two.
std::string scales_motor(const std::string& extra) {
  return R"({
  "sample_time": 0.002, "samples": 3000, "transient": 300, "noise_seed": 3, )" + extra + R"(
  "plant": {
    "A11": [[0.9]], "B11": [0.1], "C1": [1],
    "A22": [[0.995, 0.0], [0.002, 1.0]], "B22": [0.02, 0.0], "C2": [[0, 1], [1, 0]],
    "nonlinearity": {"type": "dead_zone", "right": 0.05, "left": 0.05},
    "E": [[0, 0, 0], [0.02, 0, 0], [0, 0, 0]], "Dd": [[0, 1, 0], [0, 0, 1]],
    "Bf": [[0.1, 0], [0, 0], [0, 0]], "Df": [[0, 1], [0, 0]]
  },
  "inputs": [{"name": "torque", "signal": {"type": "sine", "amplitude": 2.0, "frequency": 3.0}}],
  "disturbances": [
    {"name": "load", "signal": {"type": "sine", "amplitude": 1.0, "frequency": 11.0}},
    {"name": "enc_noise", "signal": {"type": "uniform", "low": -0.0005, "high": 0.0005}},
    {"name": "tacho_noise", "signal": {"type": "uniform", "low": -0.02, "high": 0.02}}
  ],
  "faults": ["torque_loss", "enc_drift"],
  "scenarios": [{"name": "drift", "threshold": 0.05,
                 "faults": {"enc_drift": [{"from": 1500, "to": 2500, "start": 0.0, "end": 0.02}]}}],
  "observers": [{"name": "luenberger", "L": [[0, 0], [0, 0.3], [0.3, 0]]},
                {"name": "dynamic", "K1": [[0.5]], "K2": [[0.2, -0.1]], "K3": [[0.1], [0.0], [0.05]],
                 "K4": [[0.01, 0.02], [0.0, 0.25], [0.3, 0.0]]}]
})";
}

sfd::app::Config scales_load(const std::string& text, const char* name) {
  const auto path = sfd::test::scratch(name);
  std::ofstream(path) << text;
  return sfd::app::load_config(path);
}

const char* const scales_given = R"("output_scales": [0.0005, 0.02],)";

}  // namespace

TEST_CASE("output_scales: the residual is S r of the same gains, state for state", "[output_scales]") {
  const auto plain = scales_load(scales_motor(""), "scales_plain.json");
  const auto scaled = scales_load(scales_motor(scales_given), "scales_scaled.json");
  CHECK(plain.output_scales == Eigen::Vector2d(1, 1));
  CHECK(scaled.output_scales == Eigen::Vector2d(0.0005, 0.02));
  const auto a = sfd::app::simulate(plain, plain.scenarios[0], 7);
  const auto b = sfd::app::simulate(scaled, scaled.scenarios[0], 7);
  const Eigen::Matrix2d S = scaled.output_scales.cwiseInverse().asDiagonal();
  // The plant's measured outputs are the same; the model's are S y.
  CHECK((b.y - a.y * S).cwiseAbs().maxCoeff() <= 1e-13 * (a.y * S).cwiseAbs().maxCoeff());
  for (std::size_t i = 0; i < plain.observers.size(); ++i) {
    INFO("observer " << plain.observers[i].name);
    const Eigen::MatrixXd expected = a.observers[i].r * S;
    const double size = expected.cwiseAbs().maxCoeff();
    CHECK(size > 0);
    CHECK((b.observers[i].r - expected).cwiseAbs().maxCoeff() <= 1e-10 * size);
    CHECK(b.observers[i].spectral_radius == Approx(a.observers[i].spectral_radius).epsilon(1e-12));
  }
}

TEST_CASE("output_scales: gains files and logs stay in the sensors' units", "[output_scales]") {
  auto scaled = scales_load(scales_motor(scales_given), "scales_files.json");
  const auto plain = scales_load(scales_motor(""), "scales_files_plain.json");
  // A gains file written under the scales holds the configuration's own gains (sensor units) ...
  const auto record = sfd::app::gains_record(scaled.observers[1].gains, scaled);
  CHECK(record.at("K4")[1][1].get<double>() == Approx(0.25).epsilon(1e-14));
  CHECK(record.at("K2")[0][0].get<double>() == Approx(0.2).epsilon(1e-14));
  CHECK(record.at("output_scales").size() == 2);
  const auto file = sfd::test::scratch("scales_gains.json");
  sfd::app::write_output(file, record.dump(2));
  // ... and reads back to the same gains in the model's units.
  sfd::app::add_observer_from_file(scaled, "again", file);
  const auto& back = scaled.observers.back().gains;
  CHECK((back.K4 - scaled.observers[1].gains.K4).cwiseAbs().maxCoeff() <= 1e-15);
  CHECK((back.K2 - scaled.observers[1].gains.K2).cwiseAbs().maxCoeff() <= 1e-15);
  // Under other scales the file is refused, naming output_scales among the causes.
  auto other = plain;
  CHECK_THROWS_WITH(sfd::app::add_observer_from_file(other, "again", file), Catch::Contains("output_scales"));

  // A log the unscaled run wrote (y as measured) gives, in recorded mode, S r.
  const auto dir = sfd::test::scratch("scales_log");
  std::filesystem::create_directories(dir);
  const auto streamed = sfd::app::simulate_to_file(scales_load(scales_motor(scales_given), "scales_files_2.json"),
                                                   scaled.scenarios[0], 7, 5, dir / "scaled.csv", false);
  CHECK(streamed.plot.panels.at(0).ylabel.find("[units of output_scales]") != std::string::npos);
  CHECK(sfd::app::simulate_to_file(plain, plain.scenarios[0], 7, 5, dir / "plain.csv", false)
            .plot.panels.at(0).ylabel.find("[units of y]") != std::string::npos);
  const auto written = sfd::app::read_csv(dir / "plain.csv"), written_scaled = sfd::app::read_csv(dir / "scaled.csv");
  for (const char* y : {"y1", "y2"}) {  // the CSV's y columns are as measured under both
    const auto j = written.column_index(y, "y"), js = written_scaled.column_index(y, "y");
    for (std::size_t k = 0; k < written.rows(); ++k)
      REQUIRE(std::abs(written_scaled.columns[js][k] - written.columns[j][k]) <= 1e-15 * (1 + std::abs(written.columns[j][k])));
  }
  sfd::app::RecordedOptions o;
  o.u_columns = {"torque"};
  o.y_columns = {"y1", "y2"};
  o.thresholds = {0.05, 0.05};
  o.transient = 300;
  const auto fresh = scales_load(scales_motor(scales_given), "scales_files_fresh.json");
  auto joined = o;  // two names as one comma-joined word: the error says how to give them
  joined.y_columns = {"y1,y2"};
  CHECK_THROWS_WITH(sfd::app::run_recorded(fresh, dir / "plain.csv", dir / "joined.csv", joined),
                    Catch::Contains("give several as separate words, --y-columns y1 y2"));
  sfd::app::run_recorded(fresh, dir / "plain.csv", dir / "residuals.csv", o);
  const auto rec = sfd::app::read_csv(dir / "residuals.csv");
  const auto sim = sfd::app::simulate(fresh, fresh.scenarios[0], 7);
  for (std::size_t i = 0; i < fresh.observers.size(); ++i)
    for (Eigen::Index p = 0; p < 2; ++p) {
      const std::string column = "r_" + fresh.observers[i].name + "_" + std::to_string(p + 1);
      const auto j = rec.column_index(column, "r");
      const double size = sim.observers[i].r.col(p).cwiseAbs().maxCoeff();
      REQUIRE(rec.rows() == std::size_t(sim.observers[i].r.rows()));
      for (std::size_t k = 0; k < rec.rows(); ++k)
        REQUIRE(std::abs(rec.columns[j][k] - sim.observers[i].r(Eigen::Index(k), p)) <= 1e-9 * size);
    }
}

TEST_CASE("output_scales: firmware gets the scales, and a bad list is refused", "[output_scales]") {
  const auto scaled = scales_load(scales_motor(scales_given), "scales_embed.json");
  sfd::app::EmbeddedHeaderOptions h;
  h.output_scales = scaled.output_scales;
  const auto text = sfd::app::embedded_observer_header(scaled.plant, scaled.sample_time, scaled.observers[0].gains, h).text;
  CHECK(text.find("output_scale = {") != std::string::npos);
  CHECK(text.find("0.000500000024f") != std::string::npos);  // 5e-4 rounded once to float
  h.output_scales = Eigen::Vector2d(1, 1);
  CHECK(sfd::app::embedded_observer_header(scaled.plant, scaled.sample_time, scaled.observers[0].gains, h).text
            .find("output_scale") == std::string::npos);
  CHECK_THROWS_WITH(scales_load(scales_motor(R"("output_scales": [0.0005],)"), "scales_bad1.json"),
                    Catch::Contains("output_scales: must be an array of 2 number(s)"));
  CHECK_THROWS_WITH(scales_load(scales_motor(R"("output_scales": [0.0005, 0],)"), "scales_bad2.json"),
                    Catch::Contains("output_scales[1]: must be > 0, got 0"));
  CHECK_THROWS_WITH(scales_load(scales_motor(R"("output_scale": [1, 1],)"), "scales_bad3.json"),
                    Catch::Contains("did you mean 'output_scales'"));
}

TEST_CASE("output_scales: identification warns when one sensor's residual drowns the other's", "[output_scales]") {
  const auto plain = scales_load(scales_motor(""), "scales_warn_plain.json");
  const auto scaled = scales_load(scales_motor(scales_given), "scales_warn_scaled.json");
  auto warned = [](const sfd::app::Config& c) {
    const auto seen = sfd::app::identify(c, "luenberger", 1, sfd::FrequencyBand{0, 1});
    for (const auto& w : seen.warnings)
      if (w.find("output_scales") != std::string::npos) return w;
    return std::string();
  };
  const auto w = warned(plain);
  CHECK(w.find("larger on output 'y2'") != std::string::npos);
  CHECK(warned(scaled).empty());
  // Scales that do not match the residuals' sizes: the warning names them, not their absence.
  const auto mismatched = scales_load(scales_motor(R"("output_scales": [0.0005, 2.0],)"), "scales_warn_bad.json");
  const auto w2 = warned(mismatched);
  CHECK(w2.find("larger on output 'y1'") != std::string::npos);
  CHECK(w2.find("do not match the residuals' sizes") != std::string::npos);
  CHECK(w.find("do not match") == std::string::npos);
}

TEST_CASE("a gains file with m = 0 reads as the conventional observer, nothing in it ignored", "[output_scales]") {
  auto c = scales_load(scales_motor(scales_given), "scales_m0.json");
  const auto file = sfd::test::scratch("scales_m0_gains.json");
  sfd::app::write_output(file, sfd::app::gains_record(c.observers[0].gains, c).dump());
  sfd::app::add_observer_from_file(c, "again", file);
  const auto& g = c.observers.back().gains;
  CHECK(g.K2.rows() == 0);
  CHECK(g.K2.cols() == 2);  // the shapes of DynamicGains::conventional, as from "L"
  CHECK(g.K3.rows() == 3);
  CHECK(g.K3.cols() == 0);
  CHECK((g.K4 - c.observers[0].gains.K4).cwiseAbs().maxCoeff() <= 1e-15);
  sfd::app::write_output(file, R"({"K1": [], "K2": [[1, 2]], "K3": [[], [], []], "K4": [[0, 0], [0, 0.3], [0.3, 0]]})");
  CHECK_THROWS_WITH(sfd::app::add_observer_from_file(c, "bad", file),
                    Catch::Contains("K2: must be empty when K1 is (m = 0, the conventional observer)"));
}
