#include "sfd_app/simulation.hpp"

#include <fstream>

#include <catch2/catch.hpp>

#include "../test_support.hpp"

#include "sfd/paper_example.hpp"
#include "sfd/plant_simulator.hpp"
#include "sfd_app/csv.hpp"

namespace {

using sfd::test::paper_json;

}  // namespace

TEST_CASE("simulation: the app's run equals the library chain sample for sample (noise off)", "[app][simulation]") {
  auto c = sfd::app::load_config(paper_json);
  c.disable_disturbance("d3");
  for (int type : {1, 2}) {
    CAPTURE(type);
    const auto run = sfd::app::simulate(c, c.scenarios[std::size_t(type - 1)], 0);
    namespace paper = sfd::paper;
    sfd::PlantSimulator<double, paper::Dims> sim(paper::plant());
    const auto model = sfd::nominal_model(paper::plant());
    sfd::ObserverFor<double, paper::Dims, 4> robust(model, paper::gains());
    sfd::ObserverFor<double, paper::Dims, 0> conventional(model, paper::conventional_gains());
    auto s = sim.make_step();
    double err = 0;
    std::size_t faulty = 0;
    for (int k = 0; k < paper::samples; ++k) {
      const sfd::Vector<double, 1> u(paper::input(k));
      const sfd::Vector<double, 3> d(paper::d1(k), paper::d2(k), 0.0);
      const sfd::Vector<double, 2> f = type == 1 ? sfd::Vector<double, 2>(paper::fault1_actuator(k), paper::fault1_sensor(k))
                                                 : sfd::Vector<double, 2>(paper::fault2_actuator(k), paper::fault2_sensor(k));
      CHECK(run.f(k, 0) == Approx(f(0)).margin(1e-15));
      CHECK(run.f(k, 1) == Approx(f(1)).margin(1e-15));
      REQUIRE(run.fault_active[std::size_t(k)] == (f(0) != 0.0 || f(1) != 0.0));
      if (k >= paper::transient && run.fault_active[std::size_t(k)]) ++faulty;
      sim.step(u, d, f, s);
      err = std::max(err, std::abs(robust.step(u, s.y)(0) - run.observers[0].r(k, 0)));
      err = std::max(err, std::abs(conventional.step(u, s.y)(0) - run.observers[1].r(k, 0)));
    }
    CHECK(err <= 1e-12);
    CHECK(run.observers[0].rates.faulty == faulty);
  }
  // Type 1: 201 + 201 faulty samples; type 2: the trapezoids are zero at both ends.
  CHECK(sfd::app::simulate(c, c.scenarios[0], 0).observers[0].rates.faulty == 402);
  CHECK(sfd::app::simulate(c, c.scenarios[1], 0).observers[0].rates.faulty == 2 * 599);
}

TEST_CASE("simulation: seeds are reproducible, and a recorded CSV disturbance replays the run", "[app][simulation]") {
  const auto c = sfd::app::load_config(paper_json);
  const auto a = sfd::app::simulate(c, c.scenarios[0], 5);
  const auto b = sfd::app::simulate(c, c.scenarios[0], 5);
  const auto other = sfd::app::simulate(c, c.scenarios[0], 6);
  CHECK(a.observers[0].r == b.observers[0].r);
  CHECK(a.observers[0].r != other.observers[0].r);
  CHECK(a.d.col(0) == other.d.col(0));  // only the noise stream depends on the seed

  // Write the run with its disturbances, then read d3 back from that CSV.
  const auto dir = sfd::test::scratch("sfd_sim_test");
  sfd::app::simulate_to_file(c, c.scenarios[0], 5, 5, dir / "run.csv", /*with_disturbances=*/true);
  CHECK_FALSE(std::filesystem::exists(dir / "run.csv.partial"));
  const auto table = sfd::app::read_csv(dir / "run.csv");
  const std::vector<std::string> header{"k", "t", "u", "y", "f_act", "f_sens", "r_paper", "r_conventional",
                                        "alarm_paper", "alarm_conventional", "confirmed_paper", "confirmed_conventional",
                                        "d1", "d2", "d3"};
  CHECK(table.header == header);
  std::ifstream in(paper_json);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  const std::string from = "{\"type\": \"uniform\", \"low\": -0.01, \"high\": 0.01}";
  text.replace(text.find(from), from.size(), "{\"type\": \"csv\", \"file\": \"run.csv\", \"column\": \"d3\"}");
  std::ofstream(dir / "replay.json") << text;
  const auto replay_config = sfd::app::load_config(dir / "replay.json");
  const auto replay = sfd::app::simulate(replay_config, replay_config.scenarios[0], 999);
  // %.17g round-trips doubles exactly.
  CHECK(replay.observers[0].r == a.observers[0].r);
  CHECK(replay.observers[1].r == a.observers[1].r);
}

TEST_CASE("csv: bad cells name file, row and column", "[app][csv][errors]") {
  const auto dir = sfd::test::scratch("sfd_csv_test");
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "a.csv") << "k,u\n0,1.5\n1,abc\n";
  CHECK_THROWS_WITH(sfd::app::read_csv(dir / "a.csv"), Catch::EndsWith("a.csv:3: column 'u': not a finite number: 'abc'"));
  std::ofstream(dir / "b.csv") << "k,u\n0,1.5\n1\n";
  CHECK_THROWS_WITH(sfd::app::read_csv(dir / "b.csv"), Catch::EndsWith("b.csv:3: has 1 cells, the header has 2"));
  std::ofstream(dir / "c.csv") << "k,u\n0,nan\n";
  CHECK_THROWS_WITH(sfd::app::read_csv(dir / "c.csv"), Catch::EndsWith("c.csv:2: column 'u': not a finite number: 'nan'"));
  std::ofstream(dir / "d.csv") << "k,u\n0,1\n";
  const auto t = sfd::app::read_csv(dir / "d.csv");
  CHECK_THROWS_WITH(t.column_index("v", "signal.column"), "signal.column: no column named 'v' (columns found: 'k', 'u')");
}

TEST_CASE("faults: segments interpolate and are exact at their ends", "[app][faults]") {
  const std::vector<sfd::app::FaultSegment> s{{200, 400, 0.0, 0.6}, {400, 600, 0.6, 0.6}, {600, 800, 0.6, 0.0}};
  CHECK(sfd::app::fault_value(s, 199) == 0.0);
  CHECK(sfd::app::fault_value(s, 200) == 0.0);
  CHECK(sfd::app::fault_value(s, 300) == Approx(0.3));
  CHECK(sfd::app::fault_value(s, 500) == 0.6);
  CHECK(sfd::app::fault_value(s, 700) == Approx(0.3));
  CHECK(sfd::app::fault_value(s, 800) == 0.0);
  CHECK(sfd::app::fault_value(s, 801) == 0.0);
  CHECK(sfd::app::fault_value({{5, 5, 1.0, 2.0}}, 5) == 1.0);
}

TEST_CASE("simulation: delays and per-fault rates of the paper run", "[app][simulation]") {
  const auto c = sfd::app::load_config(std::filesystem::path(SFD_SOURCE_DIR) / "examples" / "paper.json");
  const auto run = sfd::app::simulate(c, c.scenarios[0], 1, 5);
  for (const auto& o : run.observers) {
    REQUIRE(o.events.size() == 2);
    CHECK(o.events[0].onset == 400);
    CHECK(o.events[0].end == 600);
    CHECK(o.events[1].onset == 1200);
    CHECK(o.channel_missed.size() == 2);
    // The overall missed count is the sum over the (disjoint) channels.
    const double sum = o.channel_missed[0] * 201 + o.channel_missed[1] * 201;
    CHECK(sum == Approx(double(o.rates.missed)));
  }
}

TEST_CASE("simulation: thresholds from fault-free runs, per observer", "[app][simulation]") {
  auto c = sfd::app::load_config(std::filesystem::path(SFD_SOURCE_DIR) / "examples" / "paper.json");
  c.scenarios[0].rule = {sfd::app::ThresholdRule::Kind::FalseRate, 0.05, {11, 12}};
  const auto t = sfd::app::observer_thresholds(c, c.scenarios[0], 1);
  REQUIRE(t.size() == 2);
  CHECK(t[1] > 5 * t[0]);  // the conventional residual is much larger
  // On the calibration seeds themselves, fault-free, the false-alarm rate is at most the target.
  auto ff = c.scenarios[0];
  for (auto& f : ff.faults) f.clear();
  ff.rule = {sfd::app::ThresholdRule::Kind::Fixed, 0, {}};
  for (std::uint64_t seed : {11, 12}) {
    ff.threshold = t[0];
    const auto run = sfd::app::simulate(c, ff, seed);
    CHECK(run.observers[0].rates.false_rate() <= 0.05 + 1.0 / 1800);
  }
  c.scenarios[0].rule = {sfd::app::ThresholdRule::Kind::PeakFactor, 1.1, {11}};
  const auto peak = sfd::app::observer_thresholds(c, c.scenarios[0], 1);
  CHECK(peak[0] > t[0]);
}

TEST_CASE("simulation: a fault's tail, from the error dynamics, against a replay scanned by hand", "[app][simulation][tails]") {
  auto c = sfd::app::load_config(paper_json);
  const auto model = sfd::nominal_model(c.plant);
  // Slower and slower conventional observers: the tail lengthens, and is what the replay shows.
  std::size_t previous = 0;
  for (const double l : {0.3, 0.1, 0.03}) {
    sfd::DynamicGains g = sfd::DynamicGains::conventional(Eigen::Vector4d(0, 0, l, l));
    const auto e = sfd::error_dynamics(model, g);
    const double rho = sfd::spectral_radius(e.A);
    for (const auto& sc : c.scenarios) {
      const double r_t = 0.002;
      // The replay: the run's faults, then zeros far past the end (the decay to ~1e-12).
      const int extra = int(std::ceil(std::log(1e-12) / std::log(rho)));
      sfd::MatrixXd f = sfd::MatrixXd::Zero(c.samples + extra, e.Bf.cols());
      for (int k = 0; k < c.samples; ++k)
        for (Eigen::Index j = 0; j < f.cols(); ++j) f(k, j) = sfd::app::fault_value(sc.faults[std::size_t(j)], k);
      const sfd::MatrixXd r = sfd::test::replay_error_dynamics(e, sfd::MatrixXd::Zero(f.rows(), e.Bd.cols()), f);
      std::size_t longest = 0;
      long end = -1;
      for (long k = 0; k < long(f.rows()); ++k) {
        if (f.row(k).cwiseAbs().maxCoeff() > 0) {
          end = k;
          continue;
        }
        if (end >= 0 && r.row(k).norm() > 0.5 * r_t) longest = std::max(longest, std::size_t(k - end));
      }
      INFO("L = " << l << ", scenario " << sc.name << ", rho " << rho);
      CHECK(sfd::app::FaultResidual(c, sc, g).tail(r_t) == longest);
      if (sc.name == c.scenarios.front().name) {
        CHECK(longest >= previous);
        previous = longest;
      }
      // A higher threshold never needs a longer window.
      CHECK(sfd::app::FaultResidual(c, sc, g).tail(4 * r_t) <= longest);
    }
  }
  CHECK(previous > 30);  // the slowest one's tail is long: the case is not trivial
  sfd::app::Scenario none = c.scenarios.front();
  for (auto& segments : none.faults) segments.clear();
  CHECK(sfd::app::FaultResidual(c, none, c.observers.front().gains).tail(0.02) == 0);
}
