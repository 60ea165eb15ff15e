#include "sfd_app/config.hpp"
#include "sfd_app/fingerprint.hpp"
#include "sfd_app/simulation.hpp"

#include <fstream>

#include <nlohmann/json.hpp>

#include <catch2/catch.hpp>

#include "../test_support.hpp"

#include "sfd/paper_example.hpp"
#include "sfd/zero_assignment.hpp"

namespace {

using sfd::test::paper_json;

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
  const auto path = sfd::test::scratch("sfd_config_test.json");
  std::ofstream(path) << text;
  return sfd::app::load_config(path);
}

}  // namespace

TEST_CASE("config: examples/paper.json is the paper example of docs/method.md §5", "[app][config]") {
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
  REQUIRE(c.plant.nonlinearity.get_if<sfd::BacklashParams<double>>());
  CHECK(c.plant.nonlinearity.get_if<sfd::BacklashParams<double>>()->m1 == p.nonlinearity.m1);
  CHECK(c.plant.nonlinearity.get_if<sfd::BacklashParams<double>>()->D2 == p.nonlinearity.D2);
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
  const auto dir = sfd::test::scratch("sfd_gains_test");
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

TEST_CASE("config: every other check of the loader gives its message", "[app][config][errors]") {
  // One mutation of examples/paper.json per check not exercised above or by a
  // CLI test (tests/cli): the message must name the field and say what is wrong.
  struct Case {
    const char* from;
    const char* to;
    const char* message;
  };
  const Case cases[] = {
      // A dummy "description" (a key every level that has one ignores) keeps the JSON valid.
      {"\"plant\": {", "\"plant\": 3, \"description\": {", "plant: must be a JSON object"},
      {"\"sample_time\": 0.01", "\"sample_time\": 1e-310", "sample_time: 1e-310 s is so small that pi/T overflows"},
      {"\"mu_l\": 1.0", "\"mu_l\": true", "plant.mu_l: must be a number, got true"},
      {"\"samples\": 2000", "\"samples\": \"many\"", "samples: must be an integer, got \"many\""},
      {"{\"name\": \"u\",", "{\"name\": \"\",", "inputs[0].name: '' is not a name: 1 to 64 letters, digits and _ - . + (not starting with . or -), as names become file names, CSV columns and code comments"},
      {"\"name\": \"type1\"", "\"name\": \"../../escaped\"", "scenarios[0].name: '../../escaped' is not a name: 1 to 64 letters, digits and _ - . + (not starting with . or -), as names become file names, CSV columns and code comments"},
      {"\"name\": \"paper\"", "\"name\": \"a\\n#define Al\"", "observers[0].name: 'a?#define Al' is not a name: 1 to 64 letters, digits and _ - . + (not starting with . or -), as names become file names, CSV columns and code comments"},
      {"\"mu_l\": 1.0", "\"mu_l\": 0", "plant.mu_l: must be > 0 (the base-zone gain of the nonlinearity), got 0"},
      {"\"K1_frequencies\": [20.0, 6.0]", "\"K1_frequencies\": [20.0, 20.0]", "observers[0].K1_frequencies[1]: repeats K1_frequencies[0] (20 rad/s): a frequency assigned twice leaves a mode on the unit circle that no gain moves"},
      {"\"B11\": [0.4, 0.0]", "\"B11\": \"wide\"", "plant.B11: must be an array of rows or a flat array, got \"wide\""},
      {"\"A11\": [[0.8, 0.0], [0.1, 0.45]]", "\"A11\": [[0.8, 0.0], 0.1]", "plant.A11[1]: must be an array (a row)"},
      {"\"signal\": {\"type\": \"sine\", \"amplitude\": 6.0, \"frequency\": 6.0}", "\"signal\": 7",
       "inputs[0].signal: must be an object with a \"type\""},
      {"\"type\": \"uniform\",", "\"type\": \"uniform\", \"enabled\": 1,", "disturbances[2].signal.enabled: must be true or false"},
      {"\"inputs\": [", "\"inputs\": 1, \"description\": [", "inputs: must be an array of {\"name\", \"signal\"}"},
      {"{\"name\": \"d2\",", "{\"name\": \"d1\",", "disturbances[1].name: duplicate name 'd1'"},
      {"\"name\": \"conventional\", \"L\": [0, 0, 0.1, 0.1]", "\"name\": \"conventional\", \"L\": [0, 0, 0.1, 0.1], \"K4\": [1]",
       "observers[1].K4: give either L (conventional observer) or K1…K4, not both"},
      {"\"K1_frequencies\": [20.0, 6.0]", "\"K1_frequencies\": 20.0", "observers[0].K1_frequencies: must be an array of rad/s values"},
      {"\"K1_frequencies\": [20.0, 6.0],", "", "observers[0].K1: missing (give K1, K1_frequencies, or L for a conventional observer)"},
      {"{\"from\": 400, \"to\": 600, \"value\": 0.3}", "{\"from\": 400, \"to\": 600, \"value\": 0.3, \"start\": 0}",
       "scenarios[0].faults.f_act[0].value: give value, or start and end"},
      {"\"reference\": {\"paper (printed)\": {\"missed\": 13.75, \"false\": 9.74}}", "\"reference\": 5",
       "scenarios[0].reference: must be an object {label: {\"missed\", \"false\"}} in percent"},
      {"\"threshold\": 0.025", "\"threshold\": {\"false_rate\": 0.1, \"max_factor\": 2}",
       "scenarios[0].threshold: give a number, {\"false_rate\": x} or {\"max_factor\": x}"},
      {"\"threshold\": 0.025", "\"threshold\": {\"false_rate\": 1.5}", "scenarios[0].threshold.false_rate: must lie in [0, 1), got 1.5"},
      {"\"threshold\": 0.025", "\"threshold\": {\"max_factor\": 0}", "scenarios[0].threshold.max_factor: must be > 0, got 0"},
      {"\"threshold\": 0.025", "\"threshold\": {\"false_rate\": 0.1, \"seeds\": []}",
       "scenarios[0].threshold.seeds: must be a non-empty array of noise seeds"},
      {"\"faults\": {\n        \"f_act\": [{\"from\": 400", "\"faults\": 1, \"description\": {\n        \"f_act\": [{\"from\": 400",
       "scenarios[0].faults: must be an object {fault name: [segments]}"},
      {"\"f_act\": [{\"from\": 400, \"to\": 600, \"value\": 0.3}]", "\"f_act\": {\"from\": 400}",
       "scenarios[0].faults.f_act: must be an array of segments"},
      {"\"design\": {", "\"design\": 1, \"description\": {", "design: must be an object"},
      {"\"peaks\": 2,", "\"peaks\": 2, \"frequencies\": 20,", "design.frequencies: must be an array of rad/s values"},
      {"\"identify_with\": \"conventional\"", "\"identify_with\": 3", "design.identify_with: must be an observer name"},
      {"\"fault_band\": [0.0, 1.0]", "\"fault_band\": [0.0]", "design.fault_band: must be [low, high] in rad/s"},
      {"\"inputs\": [\n    {\"name\": \"u\", \"signal\": {\"type\": \"sine\", \"amplitude\": 6.0, \"frequency\": 6.0}}\n  ]",
       "\"inputs\": []", "inputs: has 0 entries, B11 has 1 columns"},
      {"\"faults\": [\"f_act\", \"f_sens\"]", "\"faults\": \"f_act\"", "faults: must be an array of fault names"},
      {"\"faults\": [\"f_act\", \"f_sens\"]", "\"faults\": [\"f_act\", 2]", "faults[1]: must be a string"},
      {"\"scenarios\": [", "\"scenarios\": [], \"description\": [", "scenarios: must be a non-empty array"},
      {"\"name\": \"type2\"", "\"name\": \"type1\"", "scenarios[1].name: duplicate name 'type1'"},
      {"\"observers\": [", "\"observers\": [], \"description\": [", "observers: must be a non-empty array"},
      {"{\"name\": \"conventional\", \"L\": [0, 0, 0.1, 0.1]}", "{\"name\": \"conventional\", \"gains_file\": 3}",
       "observers[1].gains_file: must be a path"},
      // Strict keys at every level: a misspelt key names its path and, when one is close, the key meant.
      {"\"D1\": 0.05", "\"d1\": 0.05, \"D1\": 0.05", "plant.backlash.d1: unknown key; did you mean 'D1'?"},
      {"{\"from\": 400, \"to\": 600, \"value\": 0.3}", "{\"from\": 400, \"to\": 600, \"valeu\": 0.3}",
       "scenarios[0].faults.f_act[0].valeu: unknown key; did you mean 'value'?"},
      {"\"threshold\": 0.025", "\"threshold\": {\"false_rates\": 0.1}",
       "scenarios[0].threshold.false_rates: unknown key; did you mean 'false_rate'?"},
      {"{\"missed\": 13.75, \"false\": 9.74}", "{\"missed\": 13.75, \"fals\": 9.74}",
       "scenarios[0].reference.paper (printed).fals: unknown key; did you mean 'false'?"},
      {"\"name\": \"conventional\", \"L\"", "\"name\": \"conventional\", \"gain\": 1, \"L\"", "observers[1].gain: unknown key"},
      {"{\"name\": \"u\",", "{\"nam\": \"x\", \"name\": \"u\",", "inputs[0].nam: unknown key; did you mean 'name'?"},
      {"\"type1\",", "\"type1\", \"thresold\": 1,", "scenarios[0].thresold: unknown key; did you mean 'threshold'?"},
  };
  for (const auto& c : cases) {
    CAPTURE(c.from, c.to);
    CHECK_THROWS_WITH(load_mutated(c.from, c.to), c.message);
  }
  // A CSV signal must cover the run (the CSV sits beside the mutated config).
  {
    std::ofstream csv(sfd::test::scratch("sfd_config_short.csv"));
    csv << "d3\n";
    for (int k = 0; k < 10; ++k) csv << 0.001 * k << "\n";
  }
  CHECK_THROWS_WITH(load_mutated("{\"type\": \"uniform\", \"low\": -0.01, \"high\": 0.01}",
                                 "{\"type\": \"csv\", \"file\": \"sfd_config_short.csv\", \"column\": \"d3\"}"),
                    Catch::StartsWith("disturbances[2].signal.file: ") &&
                        Catch::EndsWith("has 10 rows, the run needs 2000"));
  // A configuration reads files beside it or below only: no absolute path, no "..".
  for (const std::string& file : {std::string("/etc/passwd"), std::string("../sfd_config_short.csv"),
                                  std::string("sub/../../x.csv")}) {
    CAPTURE(file);
    CHECK_THROWS_WITH(load_mutated("{\"type\": \"uniform\", \"low\": -0.01, \"high\": 0.01}",
                                   "{\"type\": \"csv\", \"file\": \"" + file + "\", \"column\": \"d3\"}"),
                      Catch::StartsWith("disturbances[2].signal.file: '" + file + "' lies outside the configuration's "
                                        "folder") &&
                          Catch::EndsWith("or set SFD_CONFIG_FILES_ANYWHERE=1") && !Catch::Contains("root:"));
  }
  // A file beside it that is not a CSV table: its first line is not shown in the message.
  std::ofstream(sfd::test::scratch("sfd_config_secret.csv")) << "root:$6$saltsalt$hashhash:19000:0:99999:7:::\n1\n";
  CHECK_THROWS_WITH(load_mutated("{\"type\": \"uniform\", \"low\": -0.01, \"high\": 0.01}",
                                 "{\"type\": \"csv\", \"file\": \"sfd_config_secret.csv\", \"column\": \"d3\"}"),
                    Catch::Contains("a first row of 1 cell(s) that are not column names, not quoted") &&
                        !Catch::Contains("root") && !Catch::Contains("salt"));
  const auto path = sfd::test::scratch("sfd_config_top.json");
  std::ofstream(path) << "[1, 2]";
  CHECK_THROWS_WITH(sfd::app::load_config(path), path.string() + ": the top level must be a JSON object");
  auto config = sfd::app::load_config(paper_json);
  CHECK_THROWS_WITH(sfd::app::add_observer_from_file(config, "", "g.json"), Catch::StartsWith("observer: '' is not a name"));
  CHECK(sfd::app::name_from_file("dir/my gains (v2).json") == "my_gains__v2_");
  CHECK(sfd::app::name_from_file(".hidden.json") == "_.hidden");
  // A huge bad value is quoted by its first 40 characters.
  std::ofstream(path) << "{\"sample_time\": \"" + std::string(100000, 'x') + "\"}";
  CHECK_THROWS_WITH(sfd::app::load_config(path), "sample_time: must be a number, got \"" + std::string(39, 'x') + "...");
  // Nesting far deeper than any file of sfd: an error, not a stack overflow.
  std::ofstream(path) << std::string(100000, '[') + std::string(100000, ']');
  CHECK_THROWS_WITH(sfd::app::load_config(path), path.string() + ": nested deeper than 32 levels: not a file of sfd");
  CHECK_THROWS_WITH(sfd::app::add_observer_from_file(config, "paper", "g.json"),
                    "observer: an observer named 'paper' exists already");
}

TEST_CASE("config: a gains file takes sfd-design's record but no unknown key", "[app][config][errors]") {
  const std::string k = "\"K1_frequencies\": [20, 6], \"K2\": [[1], [1], [1], [1]], \"K3\": [[1, 1, 1, 1], [1, 1, 1, 1], "
                        "[1, 1, 1, 1], [1, 1, 1, 1]], \"K4\": [1, 1, 1, 1]";
  const auto g = sfd::app::parse_gains_json("{" + k + ", \"design\": {\"J\": 1}, \"assigned_frequencies\": [20, 6]}", 0.01, "g.json");
  CHECK(g.K1.rows() == 4);
  CHECK_THROWS_WITH(sfd::app::parse_gains_json("{" + k + ", \"K5\": 1}", 0.01, "g.json"), "K5: unknown key; did you mean 'K1'?");
  CHECK_THROWS_WITH(sfd::app::parse_gains_json("{" + k + ", \"desgin\": {}}", 0.01, "g.json"),
                    "desgin: unknown key; did you mean 'design'?");
  // Gains carry the fingerprint of the plant they were designed for.
  const auto paper = sfd::app::load_config(std::filesystem::path(SFD_SOURCE_DIR) / "examples" / "paper.json");
  const std::string mine = sfd::app::plant_fingerprint(paper.plant, paper.sample_time);
  CHECK(sfd::app::parse_gains_json("{" + k + ", \"plant_fingerprint\": \"" + mine + "\"}", 0.01, "g.json", mine).K1.rows() == 4);
  auto other = paper.plant;
  other.A22(0, 0) += 1e-12;  // any change of Al, B, C or T shows
  CHECK(sfd::app::plant_fingerprint(other, paper.sample_time) != mine);
  CHECK(sfd::app::plant_fingerprint(paper.plant, 0.02) != mine);
  other = paper.plant;
  other.E(0, 0) += 1;  // disturbance columns are not the observer's business
  CHECK(sfd::app::plant_fingerprint(other, paper.sample_time) == mine);
  CHECK_THROWS_WITH(
      sfd::app::parse_gains_json("{" + k + ", \"plant_fingerprint\": \"0123456789abcdef\"}", 0.01, "g.json", mine),
      Catch::StartsWith("g.json: plant_fingerprint: the gains were designed for another plant (0123456789abcdef; this one is " + mine));
}

TEST_CASE("config: every nonlinearity type reads back what nonlinearity_json writes", "[app][config][nonlinearity]") {
  for (const char* text : {R"({"type": "backlash", "m1": 0.8, "m2": 0.7, "D1": 0.05, "D2": 0.04, "v0": 0.01})",
                           R"({"type": "dead_zone", "right": 0.2, "left": 0.1, "m_right": 1.1, "m_left": 0.9})",
                           R"({"type": "saturation", "lower": -0.5, "upper": 0.7, "slope": 1.2})",
                           R"({"type": "tanh_saturation", "lower": -0.5, "upper": 0.7, "slope": 1.2})",
                           R"({"type": "prandtl_ishlinskii", "p0": 0.1, "radii": [0.1, 0.2], "weights": [0.5, 0.4],
                               "initial": [0.01, -0.02]})"}) {
    CAPTURE(text);
    const auto read = sfd::app::nonlinearity(nlohmann::json::parse(text), "n");
    CHECK(sfd::app::nonlinearity_json(read) == nlohmann::json::parse(text));
  }
  CHECK_THROWS_WITH(sfd::app::nonlinearity(nlohmann::json::parse(R"({"type": "dead_zone", "right": 0.2})"), "n"),
                    "n.left: missing");
  CHECK_THROWS_WITH(sfd::app::nonlinearity(nlohmann::json::parse(R"({"right": 0.2})"), "n"), "n.type: missing");
}

TEST_CASE("config: \"mu_l\": \"fit\" is the least-squares slope of v on x over the fault-free run",
          "[app][config][nonlinearity]") {
  std::ifstream in(std::filesystem::path(SFD_SOURCE_DIR) / "examples" / "dead_zone.json");
  std::string text(std::istreambuf_iterator<char>(in), {});
  const std::string key = "\"nonlinearity\":";
  text.replace(text.find(key), key.size(), "\"mu_l\": \"fit\", " + key);
  const auto path = sfd::test::scratch("sfd_config_fit.json");
  std::ofstream(path) << text;
  const auto c = sfd::app::load_config(path);
  REQUIRE(c.mu_l_fitted);
  // Omitted with "nonlinearity", mu_l is fitted too; with "backlash" it stays 1 (as before).
  const auto omitted = sfd::app::load_config(std::filesystem::path(SFD_SOURCE_DIR) / "examples" / "dead_zone.json");
  CHECK(omitted.mu_l_fitted);
  CHECK(omitted.plant.mu_l == c.plant.mu_l);
  CHECK(sfd::app::mu_l_note(c).find("fitted") != std::string::npos);
  // The same run from the library's own pieces: the signals, the plant, the sums. (The
  // example's noise enters y alone, so its seed does not change x or v.)
  sfd::app::Simulator sim(c.plant);
  auto step = sim.make_step();
  std::vector<std::vector<double>> u, d;
  for (std::size_t j = 0; j < c.inputs.size(); ++j)
    u.push_back(sfd::app::signal_samples(c.inputs[j].signal, c.samples, c.sample_time, 0));
  for (std::size_t j = 0; j < c.disturbances.size(); ++j)
    d.push_back(sfd::app::signal_samples(c.disturbances[j].signal, c.samples, c.sample_time, 0));
  std::vector<double> x, v;
  Eigen::VectorXd uk(c.plant.nu()), dk(c.plant.q()), f = Eigen::VectorXd::Zero(c.plant.nf());
  for (int k = 0; k < c.samples; ++k) {
    for (std::size_t j = 0; j < u.size(); ++j) uk(Eigen::Index(j)) = u[j][std::size_t(k)];
    for (std::size_t j = 0; j < d.size(); ++j) dk(Eigen::Index(j)) = d[j][std::size_t(k)];
    sim.step(uk, dk, f, step);
    if (k >= c.transient) x.push_back(step.x), v.push_back(step.v);
  }
  const auto energy = [&](double mu) {
    double e = 0;
    for (std::size_t i = 0; i < x.size(); ++i) e += (v[i] - mu * x[i]) * (v[i] - mu * x[i]);
    return e;
  };
  const double mu = c.plant.mu_l;
  CHECK(mu > 0.5);
  CHECK(mu < 0.95);  // below the outer slopes' mean: the band passes nothing
  // It minimises the energy of δ = v − mu_l x: a parabola, so both neighbours are higher.
  CHECK(energy(mu) < energy(mu * (1 + 1e-4)));
  CHECK(energy(mu) < energy(mu * (1 - 1e-4)));
  CHECK(energy(mu) < energy(c.plant.nonlinearity.suggested_mu_l()));

  std::string bad = text;
  bad.replace(bad.find("\"fit\""), 5, "\"fitted\"");
  std::ofstream(path) << bad;
  CHECK_THROWS_WITH(sfd::app::load_config(path), "plant.mu_l: must be a number or \"fit\", got \"fitted\"");
}
