#include "sfd_app/recorded.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>

#include "../test_support.hpp"

#include "sfd_app/csv.hpp"
#include "sfd_app/simulation.hpp"

namespace {
using sfd::test::paper_json;

sfd::app::RecordedOptions options(std::vector<std::string> faults, std::vector<double> thresholds,
                                  std::size_t transient = 0, int rms_window = 1, std::size_t consecutive = 5) {
  sfd::app::RecordedOptions o;
  o.u_columns = {"u"};
  o.y_columns = {"y"};
  o.fault_columns = std::move(faults);
  o.time_column = "t";
  o.thresholds = std::move(thresholds);
  o.transient = transient;
  o.rms_window = rms_window;
  o.consecutive = consecutive;
  return o;
}

std::vector<std::string> files_in(const std::filesystem::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}
}  // namespace

TEST_CASE("recorded data: simulate mode on a simulation's own CSV, for every evaluation option", "[app][recorded]") {
  auto c = sfd::app::load_config(paper_json);
  const auto dir = sfd::test::scratch("sfd_recorded_test");
  // Per scenario; a moving-RMS evaluation with per-observer thresholds from a
  // rule; other numbers of consecutive alarms and another transient.
  for (int s = 0; s < 6; ++s) {
    CAPTURE(s);
    auto sc = c.scenarios[std::size_t(s % 2)];
    c.rms_window = s < 2 ? 1 : 25;
    c.transient = s < 4 ? 200 : 350;
    c.recovery = s == 5 ? 120 : 0;  // a recovery window after each fault
    const std::size_t consecutive = s < 4 ? 5 : 1 + std::size_t(s);
    if (s >= 2) sc.rule = {sfd::app::ThresholdRule::Kind::FalseRate, 0.05, {}};
    const auto run = sfd::app::simulate(c, sc, 4, consecutive);
    // The run streamed to a file holds what the in-memory run holds, sample for sample.
    const auto streamed = sfd::app::simulate_to_file(c, sc, 4, consecutive, dir / "run.csv", false);
    const auto written = sfd::app::read_csv(dir / "run.csv");
    REQUIRE(written.header ==
            std::vector<std::string>{"k", "t", "u", "y", "f_act", "f_sens", "r_paper", "r_conventional", "alarm_paper",
                                     "alarm_conventional", "confirmed_paper", "confirmed_conventional"});
    for (Eigen::Index k = 0; k < Eigen::Index(c.samples); ++k) {
      const auto i = std::size_t(k);
      if (written.columns[1][i] != run.t[i] || written.columns[2][i] != run.u(k, 0) ||
          written.columns[3][i] != run.y(k, 0) || written.columns[4][i] != run.f(k, 0) ||
          written.columns[5][i] != run.f(k, 1) || written.columns[6][i] != run.observers[0].r(k, 0) ||
          written.columns[7][i] != run.observers[1].r(k, 0))
        FAIL("the streamed CSV differs from the in-memory run at k = " << k);
    }
    std::vector<double> thresholds;
    for (const auto& obs : run.observers) thresholds.push_back(obs.threshold);
    if (s >= 2) CHECK(thresholds[0] != thresholds[1]);
    auto o = options({"f_act", "f_sens"}, thresholds, std::size_t(c.transient), c.rms_window, consecutive);
    o.recovery = std::size_t(c.recovery);
    const auto sum = sfd::app::run_recorded(c, dir / "run.csv", dir / "res.csv", o);
    CHECK(sum.rows == std::size_t(c.samples));
    const auto res = sfd::app::read_csv(dir / "res.csv");
    REQUIRE(res.header == std::vector<std::string>{"k", "t", "r_paper", "r_conventional", "alarm_paper",
                                                   "alarm_conventional", "confirmed_paper", "confirmed_conventional"});
    for (std::size_t i = 0; i < run.observers.size(); ++i) {
      CAPTURE(i);
      // The alarm columns of both files: the evaluated residual above r_t after the
      // transient; confirmed where a run of `consecutive` alarms was seen and fewer
      // than `consecutive` quiet samples in a row have followed it since.
      const auto& o_run = run.observers[i];
      for (const auto* table : {&written, &res}) {
        const auto& alarm = table->columns[table->column_index("alarm_" + o_run.name, "test")];
        const auto& confirmed = table->columns[table->column_index("confirmed_" + o_run.name, "test")];
        std::size_t wrong = 0, in_a_row = 0, quiet = 0;
        bool confirmed_now = false, open = false;
        for (std::size_t k = 0; k < alarm.size(); ++k) {
          const bool want = int(k) >= c.transient && o_run.r_norm[k] > o_run.threshold;
          wrong += (alarm[k] != 0) != want;
          if (int(k) < c.transient) {
            wrong += confirmed[k] != 0;
            continue;
          }
          if (want) {
            open = true, quiet = 0;
            if (++in_a_row >= consecutive) confirmed_now = true;
          } else if (open) {
            in_a_row = 0;
            if (++quiet >= consecutive) open = false, confirmed_now = false;
          }
          wrong += (confirmed[k] != 0) != (open && confirmed_now);
        }
        CHECK(wrong == 0);
      }
      const auto& col = res.columns[2 + i];
      double err = 0;
      for (std::size_t k = 0; k < col.size(); ++k) err = std::max(err, std::abs(col[k] - run.observers[i].r(Eigen::Index(k), 0)));
      CHECK(err == 0.0);  // round-trip text gives the observer the same numbers
      for (const auto* got_from : {&sum.observers[i], &streamed.observers[i]}) {
      const auto& got = *got_from;
      const auto& want = run.observers[i];
      CHECK(got.threshold == want.threshold);
      CHECK(got.rates.faulty == want.rates.faulty);
      CHECK(got.rates.missed == want.rates.missed);
      CHECK(got.rates.false_alarms == want.rates.false_alarms);
      REQUIRE(got.channel_missed.size() == want.channel_missed.size());
      for (std::size_t j = 0; j < got.channel_missed.size(); ++j)
        CHECK((got.channel_missed[j] == want.channel_missed[j] ||
               (std::isnan(got.channel_missed[j]) && std::isnan(want.channel_missed[j]))));
      REQUIRE(got.events.size() == want.events.size());
      for (std::size_t e = 0; e < got.events.size(); ++e) {
        CHECK(got.events[e].onset == want.events[e].onset);
        CHECK(got.events[e].end == want.events[e].end);
        CHECK(got.events[e].detected == want.events[e].detected);
        CHECK(got.events[e].first_alarm == want.events[e].first_alarm);
        CHECK(got.events[e].confirmed == want.events[e].confirmed);
        CHECK(got.events[e].confirmed_alarm == want.events[e].confirmed_alarm);
      }
      CHECK(got.spectral_radius == want.spectral_radius);
      }
    }
    REQUIRE(sum.plot.panels.size() == run.observers.size());
  }
}

TEST_CASE("recorded data: a two-output simulation's CSV, read by the columns a simulation writes", "[app][recorded]") {
  const auto c = sfd::app::load_config(std::filesystem::path(SFD_SOURCE_DIR) / "examples" / "two_encoder_drive.json");
  const auto dir = sfd::test::scratch("sfd_recorded_two_outputs");
  const auto& sc = c.scenarios[0];
  const auto run = sfd::app::simulate(c, sc, 7, 5);
  sfd::app::simulate_to_file(c, sc, 7, 5, dir / "run.csv", false);
  CHECK(sfd::app::output_columns(c) == std::vector<std::string>{"y1", "y2"});
  CHECK(sfd::app::input_columns(c) == std::vector<std::string>{"speed_command"});
  const auto written = sfd::app::read_csv(dir / "run.csv");
  REQUIRE(written.header.size() > 4);
  CHECK(std::vector<std::string>(written.header.begin() + 2, written.header.begin() + 5) ==
        std::vector<std::string>{"speed_command", "y1", "y2"});
  std::vector<double> thresholds;
  for (const auto& obs : run.observers) thresholds.push_back(obs.threshold);
  auto o = options(c.fault_names, thresholds, std::size_t(c.transient));
  o.u_columns = sfd::app::input_columns(c);
  o.y_columns = sfd::app::output_columns(c);
  o.recovery = std::size_t(c.recovery);
  const auto sum = sfd::app::run_recorded(c, dir / "run.csv", dir / "res.csv", o);
  REQUIRE(sum.observers.size() == run.observers.size());
  for (std::size_t i = 0; i < run.observers.size(); ++i) {
    CHECK(sum.observers[i].rates.missed == run.observers[i].rates.missed);
    CHECK(sum.observers[i].rates.false_alarms == run.observers[i].rates.false_alarms);
    CHECK(sum.observers[i].rates.faulty > 0);
  }
}

TEST_CASE("recorded data: bad files name line and column and leave no output behind", "[app][recorded][errors]") {
  const auto c = sfd::app::load_config(paper_json);
  const auto dir = sfd::test::scratch("sfd_recorded_bad");
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  auto o = options({}, {0.025, 0.025});
  auto run = [&](const std::string& text) {
    std::ofstream(dir / "in.csv") << text;
    return sfd::app::run_recorded(c, dir / "in.csv", dir / "out.csv", o);
  };
  CHECK_THROWS_WITH(run("t,u\n0,1\n"),
                    Catch::Contains("--y-columns: no column named 'y' in ") &&
                        Catch::EndsWith("in.csv (columns found, split at ',': 't', 'u')"));
  CHECK_THROWS_WITH(run("t;motor_cmd;y\n0;1;2\n"), Catch::EndsWith("(columns found, split at ';': 't', 'motor_cmd', 'y')"));
  CHECK_THROWS_WITH(run("t,u,y\n0,1,2\n0.01,1,x\n"), Catch::EndsWith("in.csv:3: column 'y': not a finite number: 'x'"));
  CHECK_THROWS_WITH(run("t,u,y\n0,1,2\n0.01,1," + std::string(100, 'z') + "\n"),
                    Catch::EndsWith("not a finite number: '" + std::string(40, 'z') + "...'"));
  CHECK_THROWS_WITH(run("t,u,y\n0,1,2\n0.01,nan,2\n"), Catch::EndsWith("in.csv:3: column 'u': not a finite number: 'nan'"));
  CHECK_THROWS_WITH(run("t,u,y\n0,1,2\n0.01,1,2\n0.03,1,2\n"),
                    Catch::EndsWith("in.csv:4: column 't': time step 0.02 s (from 0.01 to 0.03), the configuration's "
                                    "sample_time is 0.01 s: off by 100 %, more than the tolerance of 1 % (--time-tolerance)"));
  CHECK_THROWS_WITH(run("t,u,y\n0,1,2\n0.01,1\n"), Catch::EndsWith("in.csv:3: has 2 cells, the header has 3"));
  CHECK_THROWS_WITH(run("t,u,y\n0,1,2\n\"0.01,1,2\n"), Catch::EndsWith("in.csv:3: a quoted field is not closed on its line"));
  CHECK(files_in(dir) == std::vector<std::string>{"in.csv"});  // no output, no temporary file
  o.y_columns = {"y", "y"};
  CHECK_THROWS_WITH(run("t,u,y\n0,1,2\n"), "y columns: the plant has 1 output(s), 2 column(s) given");
  o.y_columns = {"y"};
  CHECK_THROWS_WITH(sfd::app::run_recorded(c, dir / "absent.csv", dir / "out.csv", o), Catch::EndsWith("absent.csv: cannot open file"));
  o.thresholds = {0.025, std::nan("")};
  CHECK_THROWS_WITH(run("t,u,y\n0,1,2\n"), "threshold: observer 'conventional': must be finite and >= 0, got nan");
  o.thresholds = {0.025, -1};
  CHECK_THROWS_WITH(run("t,u,y\n0,1,2\n"), "threshold: observer 'conventional': must be finite and >= 0, got -1");
  o.thresholds = {0.025};
  CHECK_THROWS_WITH(run("t,u,y\n0,1,2\n"), "threshold: 1 threshold(s) for 2 observer(s)");
  o.thresholds = {0.025, 0.025};
  CHECK_THROWS_WITH(sfd::app::run_recorded(c, dir / "in.csv", dir / "in.csv", o),
                    Catch::Contains("--recorded-out: '") && Catch::Contains("is the input file"));
  const auto ok = run("t,u,y\n0,1,2\n0.01,1,2\n");
  CHECK(ok.rows == 2);
  CHECK(std::filesystem::exists(dir / "out.csv"));
}

TEST_CASE("recorded data: logger dialects and jitter", "[app][recorded]") {
  const auto c = sfd::app::load_config(paper_json);
  const auto dir = sfd::test::scratch("sfd_recorded_dialects");
  std::filesystem::create_directories(dir);
  auto o = options({"fault"}, {0.025, 0.025});
  // The same three samples, written as three loggers would.
  const std::string plain = "t,u,y,fault\n0,1,2,0\n0.01,1,2.5,1\n0.02,1,2.25,0\n";
  const std::string semicolon = "# logger v2\n# started 12:00\n\"t\";\"u\";\"y\";\"fault\"\n0;1;2;0\n\n0.01;1;2.5;1\n0.02;1;2.25;0\n";
  const std::string tabs = "t\tu\ty\tfault\n0\t1\t2\t0\n0.01\t 1\t2.5\t1\n0.02\t1\t2.25\t0\n";
  std::vector<std::vector<double>> residuals;
  for (const auto& text : {plain, semicolon, tabs}) {
    std::ofstream(dir / "in.csv") << text;
    const auto sum = sfd::app::run_recorded(c, dir / "in.csv", dir / "out.csv", o);
    CHECK(sum.rows == 3);
    CHECK(sum.observers[0].rates.faulty == 1);
    residuals.push_back(sfd::app::read_csv(dir / "out.csv").columns[2]);
  }
  // Decimal commas beside ';' or tabs, found by themselves or asked for; a byte order mark.
  const std::string comma = "\xEF\xBB\xBFt;u;y;fault\n0;1;2;0\n0,01;1;2,5;1\n0,02;1;2,25;0\n";
  const std::string comma_tabs = "t\tu\ty\tfault\n0\t1\t2\t0\n0,01\t1\t2,5\t1\n0,02\t1\t2,25\t0\n";
  for (const auto& text : {comma, comma_tabs}) {
    std::ofstream(dir / "in.csv") << text;
    for (auto mark : {sfd::app::DecimalMark::Auto, sfd::app::DecimalMark::Comma}) {
      o.decimal = mark;
      CHECK(sfd::app::run_recorded(c, dir / "in.csv", dir / "out.csv", o).rows == 3);
      residuals.push_back(sfd::app::read_csv(dir / "out.csv").columns[2]);
    }
  }
  for (std::size_t i = 1; i < residuals.size(); ++i) CHECK(residuals[i] == residuals[0]);
  std::ofstream(dir / "in.csv") << comma;
  o.decimal = sfd::app::DecimalMark::Point;
  CHECK_THROWS_WITH(sfd::app::run_recorded(c, dir / "in.csv", dir / "out.csv", o),
                    Catch::EndsWith("in.csv:3: column 'y': not a finite number: '2,5' (it reads with a decimal comma: "
                                    "--decimal comma)"));
  o.decimal = sfd::app::DecimalMark::Comma;
  std::ofstream(dir / "in.csv") << plain;
  CHECK_THROWS_WITH(sfd::app::run_recorded(c, dir / "in.csv", dir / "out.csv", o),
                    Catch::Contains("so ',' cannot be the decimal mark"));
  std::ofstream(dir / "in.csv") << "t;u;y;fault\n0;1;2;0\n0.01;1;2.5;1\n";  // points with ';': Auto reads them
  o.decimal = sfd::app::DecimalMark::Auto;
  CHECK(sfd::app::run_recorded(c, dir / "in.csv", dir / "out.csv", o).rows == 2);
  o.decimal = sfd::app::DecimalMark::Comma;
  CHECK_THROWS_WITH(sfd::app::run_recorded(c, dir / "in.csv", dir / "out.csv", o),
                    Catch::EndsWith("(it reads with a decimal point: --decimal point)"));
  o.decimal = sfd::app::DecimalMark::Auto;
  // A line without end is refused at the bound, not read whole.
  {
    std::ofstream f(dir / "in.csv");
    f << "t,u,y,fault\n0,1,2,0\n";
    f << std::string(sfd::app::default_max_line + 10, '1');
  }
  CHECK_THROWS_WITH(sfd::app::run_recorded(c, dir / "in.csv", dir / "out.csv", o),
                    Catch::Contains("in.csv:3: the line is longer than 1048576 bytes"));
  std::istringstream endless("t,u,y,fault\n" + std::string(sfd::app::default_max_line + 10, '2'));
  sfd::app::OutputFile sink(dir / "sink.csv");
  CHECK_THROWS_WITH(sfd::app::run_recorded(c, endless, "a stream", sink, o),
                    Catch::Contains("a stream:2: the line is longer than"));
  // Float32 time stamps jitter by far less than 1 % of T; a looser tolerance admits more.
  std::ofstream(dir / "in.csv") << "t,u,y,fault\n1000,1,2,0\n1000.0100098,1,2,0\n1000.0199585,1,2,0\n";
  CHECK(sfd::app::run_recorded(c, dir / "in.csv", dir / "out.csv", o).rows == 3);
  std::ofstream(dir / "in.csv") << "t,u,y,fault\n0,1,2,0\n0.0104,1,2,0\n";
  CHECK_THROWS(sfd::app::run_recorded(c, dir / "in.csv", dir / "out.csv", o));
  o.time_tolerance = 0.05;
  CHECK(sfd::app::run_recorded(c, dir / "in.csv", dir / "out.csv", o).rows == 2);
  o.time_tolerance = 0;
  CHECK_THROWS_WITH(sfd::app::run_recorded(c, dir / "in.csv", dir / "out.csv", o),
                    "time tolerance: must lie in (0, 1) (a fraction of sample_time), got 0");
}

TEST_CASE("recorded data: streams from a stream, writes through a FIFO, refuses a link to a file", "[app][recorded]") {
  const auto c = sfd::app::load_config(paper_json);
  const auto dir = sfd::test::scratch("sfd_recorded_through");
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto o = options({}, {0.025, 0.025});
  std::istringstream in("t,u,y\n0,1,2\n0.01,1,2\n");
  {
    sfd::app::OutputFile out(dir / "from_stream.csv");
    CHECK(sfd::app::run_recorded(c, in, "a stream", out, o).rows == 2);
    out.commit();
  }
  CHECK(sfd::app::read_csv(dir / "from_stream.csv").rows() == 2);
  // A symbolic link to a file is refused (written through, its target would change
  // before the command's commit): the link stays, its target keeps its contents.
  std::ofstream(dir / "target.csv") << "old\n";
  std::filesystem::create_symlink(dir / "target.csv", dir / "link.csv");
  std::ofstream(dir / "in.csv") << "t,u,y\n0,1,2\n0.01,1,2\n";
  CHECK_THROWS_WITH(sfd::app::run_recorded(c, dir / "in.csv", dir / "link.csv", o),
                    Catch::Contains("link.csv: is a symbolic link to ") && Catch::Contains("give the target's own path"));
  CHECK(std::filesystem::is_symlink(dir / "link.csv"));
  std::string kept;
  std::getline(std::ifstream(dir / "target.csv"), kept);
  CHECK(kept == "old");
  std::filesystem::create_symlink(dir / "nowhere.csv", dir / "dangling.csv");
  CHECK_THROWS_WITH(sfd::app::run_recorded(c, dir / "in.csv", dir / "dangling.csv", o),
                    Catch::Contains("is a symbolic link that leads nowhere"));
  CHECK(!std::filesystem::exists(dir / "nowhere.csv"));
  // So is a FIFO (read here by a child process): it is not replaced by a regular file.
  REQUIRE(::mkfifo((dir / "fifo").c_str(), 0600) == 0);
  const pid_t child = ::fork();
  if (child == 0) {
    {
      std::ifstream fifo(dir / "fifo");
      std::ofstream copy(dir / "from_fifo.csv");
      copy << fifo.rdbuf();
    }  // flushed and closed before _exit, which runs no destructors
    ::_exit(0);
  }
  sfd::app::run_recorded(c, dir / "in.csv", dir / "fifo", o);
  int status = 0;
  ::waitpid(child, &status, 0);
  CHECK(std::filesystem::is_fifo(dir / "fifo"));
  CHECK(sfd::app::read_csv(dir / "from_fifo.csv").rows() == 2);
}

TEST_CASE("a missing column of a wide or binary header gives a short, printable message", "[recorded]") {
  std::string header;
  for (int j = 0; j < 100000; ++j) header += (j ? "," : "") + std::string("c") + std::to_string(j);
  const auto message = [](const std::string& first_row) {
    std::istringstream in(first_row + "\n1\n");
    sfd::app::CsvReader reader(in, "wide.csv");
    try {
      reader.column("y", "--y-columns");
    } catch (const sfd::Error& e) {
      return std::string(e.what());
    }
    return std::string("a missing column was found");
  };
  std::string what = message(header);
  CHECK(what.size() < 2000);
  CHECK(what.find("'c19' and 99980 more") != std::string::npos);
  CHECK(what.find("no column named 'y'") != std::string::npos);
  header[1] = '\x1b';  // an escape byte in the first name: not a header, not quoted
  what = message(header);
  CHECK(what.find('\x1b') == std::string::npos);
  CHECK(what.find("c1") == std::string::npos);
  CHECK(what.find("a first row of 100000 cell(s) that are not column names") != std::string::npos);
}

TEST_CASE("columns given as one comma-joined word get a hint", "[recorded]") {
  std::istringstream in("t,s0,s1\n0,1,2\n");
  sfd::app::CsvReader reader(in, "two.csv");
  CHECK_THROWS_WITH(reader.column("s0,s1", "--y-columns"),
                    Catch::Contains("give several as separate words, --y-columns s0 s1"));
  CHECK(reader.column("s1", "--y-columns") == 2);
}
