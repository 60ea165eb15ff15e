#include "sfd_app/recorded.hpp"

#include <cmath>
#include <fstream>

#include <catch2/catch.hpp>

#include "../test_support.hpp"

#include "sfd_app/csv.hpp"
#include "sfd_app/simulation.hpp"

namespace {
using sfd::test::paper_json;
}

TEST_CASE("recorded data: fed the simulated u, y it reproduces the simulated residuals and rates", "[app][recorded]") {
  auto c = sfd::app::load_config(paper_json);
  const auto dir = std::filesystem::temp_directory_path() / "sfd_recorded_test";
  // Per scenario, and again with a moving-RMS evaluation and per-observer thresholds from a rule.
  for (int s = 0; s < 4; ++s) {
    CAPTURE(s);
    auto sc = c.scenarios[std::size_t(s % 2)];
    c.rms_window = s < 2 ? 1 : 25;
    if (s >= 2) sc.rule = {sfd::app::ThresholdRule::Kind::FalseRate, 0.05, {}};
    const auto run = sfd::app::simulate(c, sc, 4);
    sfd::app::write_run_csv(dir / "run.csv", c, run, false);
    std::vector<double> thresholds;
    for (const auto& obs : run.observers) thresholds.push_back(obs.threshold);
    if (s >= 2) CHECK(thresholds[0] != thresholds[1]);
    sfd::app::RecordedOptions o{{"u"}, {"y"}, {"f_act", "f_sens"}, "t", thresholds, std::size_t(c.transient),
                                c.rms_window};
    const auto sum = sfd::app::run_recorded(c, dir / "run.csv", dir / "res.csv", o);
    CHECK(sum.rows == std::size_t(c.samples));
    const auto res = sfd::app::read_csv(dir / "res.csv");
    REQUIRE(res.header == std::vector<std::string>{"k", "t", "r_paper", "r_conventional"});
    for (std::size_t i = 0; i < run.observers.size(); ++i) {
      const auto& col = res.columns[2 + i];
      double err = 0;
      for (std::size_t k = 0; k < col.size(); ++k) err = std::max(err, std::abs(col[k] - run.observers[i].r(Eigen::Index(k), 0)));
      CHECK(err == 0.0);  // %.17g round-trips u and y exactly, so the observer sees the same numbers
      CHECK(sum.rates[i].missed == run.observers[i].rates.missed);
      CHECK(sum.rates[i].false_alarms == run.observers[i].rates.false_alarms);
    }
  }
}

TEST_CASE("recorded data: bad files name row and column and leave no output behind", "[app][recorded][errors]") {
  const auto c = sfd::app::load_config(paper_json);
  const auto dir = std::filesystem::temp_directory_path() / "sfd_recorded_bad";
  std::filesystem::create_directories(dir);
  std::filesystem::remove(dir / "out.csv");
  sfd::app::RecordedOptions o{{"u"}, {"y"}, {}, "t", {0.025, 0.025}, 0, 1};
  auto run = [&](const std::string& text) {
    std::ofstream(dir / "in.csv") << text;
    return sfd::app::run_recorded(c, dir / "in.csv", dir / "out.csv", o);
  };
  CHECK_THROWS_WITH(run("t,u\n0,1\n"), Catch::EndsWith("in.csv: no column named 'y'"));
  CHECK_THROWS_WITH(run("t,u,y\n0,1,2\n0.01,1,x\n"), Catch::EndsWith("in.csv:3: column 'y': not a finite number: 'x'"));
  CHECK_THROWS_WITH(run("t,u,y\n0,1,2\n0.01,nan,2\n"), Catch::EndsWith("in.csv:3: column 'u': not a finite number: 'nan'"));
  CHECK_THROWS_WITH(run("t,u,y\n0,1,2\n0.01,1,2\n0.03,1,2\n"),
                    Catch::EndsWith("in.csv:4: column 't': time step 0.02 s, the configuration's sample_time is 0.01 s"));
  CHECK_THROWS_WITH(run("t,u,y\n0,1,2\n0.01,1\n"), Catch::EndsWith("in.csv:3: has 2 cells, the header has 3"));
  CHECK_FALSE(std::filesystem::exists(dir / "out.csv"));
  CHECK_FALSE(std::filesystem::exists(dir / "out.csv.partial"));
  o.y_columns = {"y", "y"};
  CHECK_THROWS_WITH(run("t,u,y\n0,1,2\n"), "y columns: the plant has 1 output(s), 2 column(s) given");
  o.y_columns = {"y"};
  CHECK_THROWS_WITH(sfd::app::run_recorded(c, dir / "absent.csv", dir / "out.csv", o), Catch::EndsWith("absent.csv: cannot open file"));
  o.thresholds = {0.025, std::nan("")};
  CHECK_THROWS_WITH(run("t,u,y\n0,1,2\n"), "threshold: must be finite and >= 0, got nan");
  o.thresholds = {0.025};
  CHECK_THROWS_WITH(run("t,u,y\n0,1,2\n"), "threshold: 1 threshold(s) for 2 observer(s)");
  o.thresholds = {0.025, 0.025};
  const auto ok = run("t,u,y\n0,1,2\n0.01,1,2\n");
  CHECK(ok.rows == 2);
  CHECK(std::filesystem::exists(dir / "out.csv"));
}
