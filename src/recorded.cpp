#include "sfd_app/recorded.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>

#include "sfd/error_dynamics.hpp"
#include "sfd/evaluation.hpp"
#include "sfd/observer.hpp"
#include "sfd/stability.hpp"
#include "sfd_app/csv.hpp"
#include "sfd_app/plots.hpp"
#include "sfd_app/streaming_evaluation.hpp"

namespace sfd::app {

RecordedSummary run_recorded(const Config& c, std::istream& in, const std::string& source, OutputFile& residuals,
                             const RecordedOptions& o) {
  if (Eigen::Index(o.u_columns.size()) != c.plant.nu())
    detail::raise("u columns", "the plant has ", c.plant.nu(), " input(s), ", o.u_columns.size(), " column(s) given");
  if (Eigen::Index(o.y_columns.size()) != c.plant.p())
    detail::raise("y columns", "the plant has ", c.plant.p(), " output(s), ", o.y_columns.size(), " column(s) given");
  if (!(o.time_tolerance > 0 && o.time_tolerance < 1))
    detail::raise("time tolerance", "must lie in (0, 1) (a fraction of sample_time), got ", o.time_tolerance);
  CsvReader reader(in, source);
  auto columns = [&](const std::vector<std::string>& names, const char* option) {
    std::vector<std::size_t> idx;
    for (const auto& n : names) idx.push_back(reader.column(n, option));
    return idx;
  };
  const auto ui = columns(o.u_columns, "--u-columns"), yi = columns(o.y_columns, "--y-columns"),
             fi = columns(o.fault_columns, "--fault-columns");
  const bool timed = !o.time_column.empty();
  const std::size_t ti = timed ? reader.column(o.time_column, "--time-column") : 0;

  StreamingEvaluationOptions eo;
  eo.thresholds = o.thresholds;
  eo.fault_channels = fi.size();
  eo.transient = o.transient;
  eo.rms_window = o.rms_window;
  eo.recovery = o.recovery;
  eo.sample_time = c.sample_time;
  eo.consecutive = o.consecutive;
  StreamingEvaluation evaluation(c, eo);

  CsvRowWriter out(residuals.stream());
  out.text("k");
  if (timed) out.text("t");
  for (const auto& name : residual_columns(c)) out.text(name);
  out.end_row();

  VectorXd u(c.plant.nu()), y(c.plant.p());
  std::vector<std::string> cells;
  std::vector<bool> active(fi.size());
  double t_prev = 0;
  std::size_t k = 0;
  while (reader.next(cells)) {
    auto value = [&](std::size_t j) {
      double v = 0;
      if (!parse_csv_number(cells[j], v))
        detail::raise(reader.where(), "column '", reader.header()[j], "': not a finite number: '", excerpt(cells[j]),
                      "'");
      return v;
    };
    for (std::size_t i = 0; i < ui.size(); ++i) u(Eigen::Index(i)) = value(ui[i]);
    for (std::size_t i = 0; i < yi.size(); ++i) y(Eigen::Index(i)) = value(yi[i]);
    for (std::size_t j = 0; j < fi.size(); ++j) active[j] = value(fi[j]) != 0.0;
    const double t = timed ? value(ti) : double(k) * c.sample_time;
    if (timed && k > 0) {
      const double step = t - t_prev;
      if (!(std::abs(step - c.sample_time) <= o.time_tolerance * c.sample_time)) {
        char msg[320];
        std::snprintf(msg, sizeof msg,
                      "column '%s': time step %.9g s (from %.12g to %.12g), the configuration's sample_time is "
                      "%.9g s: off by %.3g %%, more than the tolerance of %.3g %% (--time-tolerance)",
                      o.time_column.c_str(), step, t_prev, t, c.sample_time,
                      100 * std::abs(step - c.sample_time) / c.sample_time, 100 * o.time_tolerance);
        detail::raise(reader.where(), msg);
      }
    }
    t_prev = t;
    const auto bad = evaluation.add(t, u, y, active);
    if (bad)
      detail::raise(reader.where(), "observer '", c.observers[*bad].name, "': the residual is not finite (rho(A~) = ",
                    evaluation.evaluations()[*bad].spectral_radius, ")");
    out.index(k);
    if (timed) out.number(t);
    for (std::size_t i = 0; i < c.observers.size(); ++i) {
      const auto& r = evaluation.residual(i);
      for (Eigen::Index j = 0; j < r.size(); ++j) out.number(r(j));
    }
    out.end_row();
    ++k;
  }
  RecordedSummary sum;
  sum.rows = k;
  sum.observers = evaluation.evaluations();
  sum.plot = evaluation.figure("Residuals, recorded " + source);
  return sum;
}

RecordedSummary run_recorded(const Config& c, const std::filesystem::path& input, const std::filesystem::path& output,
                             const RecordedOptions& o) {
  check_not_input(output, input, "--recorded-out");
  std::ifstream file;
  if (input != "-") {
    file.open(input);
    if (!file) detail::raise(input.string(), "cannot open file");
  }
  OutputFile out(output);
  RecordedSummary sum = run_recorded(c, input == "-" ? std::cin : file, input == "-" ? "standard input" : input.string(),
                                     out, o);
  out.commit();
  return sum;
}

}  // namespace sfd::app
