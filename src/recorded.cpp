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

  const auto model = nominal_model(c.plant);
  using Obs = Observer<double, Dynamic, Dynamic, Dynamic, Dynamic>;
  std::vector<Obs> observers;
  RecordedSummary sum;
  if (o.thresholds.size() != c.observers.size())
    detail::raise("threshold", o.thresholds.size(), " threshold(s) for ", c.observers.size(), " observer(s)");
  for (std::size_t i = 0; i < c.observers.size(); ++i) {
    const auto& spec = c.observers[i];
    const double t = o.thresholds[i];
    if (!std::isfinite(t) || t < 0)
      detail::raise("threshold", "observer '", spec.name, "': must be finite and >= 0, got ", t);
    observers.emplace_back(model, spec.gains);
    ObserverEvaluation e;
    e.name = spec.name;
    e.threshold = t;
    e.spectral_radius = spectral_radius(error_dynamics(model, spec.gains).A);
    sum.observers.push_back(e);
  }
  std::vector<MovingRms> rms(observers.size(), MovingRms(o.rms_window));
  std::vector<AlarmEvaluator> eval(observers.size(), AlarmEvaluator(fi.size(), o.transient, o.consecutive));
  const bool signed_plot = c.plant.p() == 1 && o.rms_window == 1;
  std::vector<StreamingSeries> plotted(observers.size());
  FaultIntervals faults;

  std::FILE* out = residuals.stream();
  std::fprintf(out, "k%s", timed ? ",t" : "");
  for (const auto& spec : c.observers) {
    if (c.plant.p() == 1) {
      std::fprintf(out, ",r_%s", spec.name.c_str());
    } else {
      for (Eigen::Index j = 0; j < c.plant.p(); ++j) std::fprintf(out, ",r_%s_%ld", spec.name.c_str(), long(j + 1));
    }
  }
  std::fputc('\n', out);

  VectorXd u(c.plant.nu()), y(c.plant.p());
  std::vector<std::string> cells;
  std::vector<bool> active(fi.size());
  double t_prev = 0, first_t = 0, transient_end_t = 0;
  std::size_t k = 0;
  char buf[32];
  auto put = [&](double v) {  // shortest round-trip text: exact and fast
    std::fputc(',', out);
    const auto res = std::to_chars(buf, buf + sizeof buf, v);
    std::fwrite(buf, 1, std::size_t(res.ptr - buf), out);
  };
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
    bool faulty = false;
    for (std::size_t j = 0; j < fi.size(); ++j) faulty = (active[j] = value(fi[j]) != 0.0) || faulty;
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
    if (k == 0) first_t = t;
    if (k + 1 == o.transient) transient_end_t = t;
    faults.add(t, faulty);
    std::fprintf(out, "%zu", k);
    if (timed) put(t);
    for (std::size_t i = 0; i < observers.size(); ++i) {
      const auto& r = observers[i].step(u, y);
      for (Eigen::Index j = 0; j < r.size(); ++j) put(r(j));
      const double norm = r.norm();
      if (!std::isfinite(norm))
        detail::raise(reader.where(), "observer '", c.observers[i].name, "': the residual is not finite (rho(A~) = ",
                      sum.observers[i].spectral_radius, ")");
      const double evaluated = o.rms_window > 1 ? rms[i](norm) : norm;
      const bool alarm = evaluated > o.thresholds[i];
      eval[i].add(alarm, active);
      plotted[i].add(t, signed_plot ? r(0) : evaluated, k >= o.transient && alarm, k >= o.transient);
    }
    std::fputc('\n', out);
    ++k;
  }
  sum.rows = k;
  for (std::size_t i = 0; i < observers.size(); ++i) {
    sum.observers[i].rates = eval[i].rates();
    sum.observers[i].channel_missed = eval[i].channel_missed();
    sum.observers[i].events = eval[i].events();
  }
  ResidualPlot plot;
  plot.title = "Residuals, recorded " + source;
  plot.faults = faults.intervals();
  if (o.transient > 0 && k > 0) plot.transient = {first_t, k >= o.transient ? transient_end_t : t_prev};
  plot.signed_residual = signed_plot;
  plot.rms = o.rms_window > 1;
  for (std::size_t i = 0; i < observers.size(); ++i) {
    ResidualPanel p;
    p.evaluation = sum.observers[i];
    plotted[i].output(p.residual, p.alarms, p.peak);
    plot.panels.push_back(std::move(p));
  }
  sum.plot = residual_figure(plot);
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
