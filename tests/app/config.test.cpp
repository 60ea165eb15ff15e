#include "sfd_app/config.hpp"

#include <fstream>

#include <catch2/catch.hpp>

#include "sfd/paper_example.hpp"
#include "sfd/zero_assignment.hpp"

namespace {

const std::filesystem::path paper_json = std::filesystem::path(SFD_SOURCE_DIR) / "examples" / "paper.json";

std::string paper_text() {
  std::ifstream in(paper_json);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

/// Writes `text` with one literal replacement to a temporary config and loads it.
sfd::app::Config load_mutated(const std::string& from, const std::string& to) {
  std::string text = paper_text();
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  text.replace(at, from.size(), to);
  const auto path = std::filesystem::temp_directory_path() / "sfd_config_test.json";
  std::ofstream(path) << text;
  return sfd::app::load_config(path);
}

}  // namespace

TEST_CASE("config: examples/paper.json is the paper example of SPEC §5", "[app][config]") {
  const auto c = sfd::app::load_config(paper_json);
  const auto p = sfd::paper::plant();
  CHECK(c.sample_time == sfd::paper::sample_time);
  CHECK(c.samples == sfd::paper::samples);
  CHECK(c.transient == sfd::paper::transient);
  CHECK(c.plant.A11 == p.A11);
  CHECK(c.plant.B11 == p.B11);
  CHECK(c.plant.C1 == p.C1);
  CHECK(c.plant.A22 == p.A22);
  CHECK(c.plant.B22 == p.B22);
  CHECK(c.plant.C2 == p.C2);
  CHECK(c.plant.dA == p.dA);
  CHECK(c.plant.dB == p.dB);
  CHECK(c.plant.E == p.E);
  CHECK(c.plant.Dd == p.Dd);
  CHECK(c.plant.Bf == p.Bf);
  CHECK(c.plant.Df == p.Df);
  CHECK(c.plant.backlash.m1 == p.backlash.m1);
  CHECK(c.plant.backlash.D2 == p.backlash.D2);
  CHECK(c.plant.mu_l == p.mu_l);
  REQUIRE(c.observers.size() == 2);
  const auto g = sfd::paper::gains();
  CHECK(c.observers[0].gains.K1 == g.K1);
  CHECK(c.observers[0].gains.K2 == g.K2);
  CHECK(c.observers[0].gains.K3 == g.K3);
  CHECK(c.observers[0].gains.K4 == g.K4);
  CHECK(c.observers[1].gains.K1.rows() == 0);
  CHECK(c.observers[1].gains.K4 == sfd::paper::conventional_gains().K4);
  REQUIRE(c.scenarios.size() == 2);
  CHECK(c.scenarios[0].threshold == sfd::paper::threshold_type1);
  CHECK(c.scenarios[1].threshold == sfd::paper::threshold_type2);
}

TEST_CASE("config: bad input names the field", "[app][config][errors]") {
  using sfd::app::load_config;
  CHECK_THROWS_WITH(load_config("/nonexistent/x.json"), "/nonexistent/x.json: cannot open file");
  CHECK_THROWS_WITH(load_mutated("\"samples\": 2000,", "\"samples\": 0,"), "samples: must lie in [1, 100000000], got 0");
  CHECK_THROWS_WITH(load_mutated("\"samples\": 2000,", "\"samples\": 20.5,"), "samples: must be an integer, got 20.5");
  CHECK_THROWS_WITH(load_mutated("\"transient\": 200,", "\"transient\": 5000,"),
                    "transient: must lie in [0, 1999], got 5000");
  CHECK_THROWS_WITH(load_mutated("\"A11\": [[0.8, 0.0], [0.1, 0.45]]", "\"A11\": [[0.8, 0.0], [0.1]]"),
                    "plant.A11[1]: has 1 entries, row 0 has 2");
  CHECK_THROWS_WITH(load_mutated("\"C2\": [[0, 1]]", "\"C2\": [[0, 1, 2]]"),
                    "plant.C2: expected 1x2 (p x n2), got 1x3");
  CHECK_THROWS_WITH(load_mutated("\"Dd\": [[0, 0, 1]]", "\"Dd\": [[0, 1]]"),
                    "plant.Dd: expected 1x3 (p x q, one column per disturbance), got 1x2");
  CHECK_THROWS_WITH(load_mutated("\"m2\": 0.8", "\"m2\": -0.8"), "plant.backlash.m2: must be > 0, got -0.8");
  CHECK_THROWS_WITH(load_mutated("\"m2\": 0.8,", ""), "plant.backlash.m2: missing");
  CHECK_THROWS_WITH(load_mutated("\"dA\": [[-0.05, 0", "\"dA\": [[1e999, 0"),
                    Catch::Contains("not a finite number in the JSON") && Catch::Contains("1e999"));
  CHECK_THROWS_WITH(load_mutated("\"type\": \"uniform\"", "\"type\": \"gaussian\""),
                    "disturbances[2].signal.type: unknown signal type 'gaussian' (off, constant, sine, uniform, csv)");
  CHECK_THROWS_WITH(load_mutated("\"low\": -0.01, \"high\": 0.01", "\"low\": 0.01, \"high\": -0.01"),
                    "disturbances[2].signal.high: must be >= low (0.01), got -0.01");
  CHECK_THROWS_WITH(load_mutated("{\"name\": \"conventional\", \"L\"", "{\"name\": \"paper\", \"L\""),
                    "observers[1].name: duplicate name 'paper'");
  CHECK_THROWS_WITH(load_mutated("\"K2\": [0.10126,", "\"K1\": [[1]], \"K2\": [0.10126,"),
                    "observers[0].K1: give K1 or K1_frequencies, not both");
  CHECK_THROWS_WITH(load_mutated("\"from\": 1200, \"to\": 1400, \"value\": -0.4}]",
                                 "\"from\": 1400, \"to\": 1200, \"value\": -0.4}]"),
                    "scenarios[0].faults.f_sens[0].to: must be >= from (1400), got 1200");
  CHECK_THROWS_WITH(load_mutated("\"threshold\": 0.025", "\"threshold\": -1"),
                    "scenarios[0].threshold: must be >= 0, got -1");
}

TEST_CASE("config: gains from a gains file", "[app][config]") {
  const auto dir = std::filesystem::temp_directory_path() / "sfd_gains_test";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "g.json") << R"({"K1_frequencies": [20, 6], "K2": [0.1, 0.1, -0.1, -0.3],
    "K3": [[0,0,0,0],[0,0,0,0],[0,0,0,0],[0,0,0,0]], "K4": [0.5, 0, 0.3, 0.6]})";
  std::string text = paper_text();
  const std::string from = "{\"name\": \"conventional\", \"L\": [0, 0, 0.1, 0.1]}";
  text.replace(text.find(from), from.size(), "{\"name\": \"from_file\", \"gains_file\": \"g.json\"}");
  std::ofstream(dir / "c.json") << text;
  const auto c = sfd::app::load_config(dir / "c.json");
  CHECK(c.observers[1].gains.K1.isApprox(sfd::zero_assignment_K1({20, 6}, 0.01)));
  CHECK(c.observers[1].gains.K4(3, 0) == 0.6);
  std::filesystem::remove(dir / "g.json");
  CHECK_THROWS_WITH(sfd::app::load_config(dir / "c.json"), Catch::EndsWith("g.json: cannot open file"));
}
