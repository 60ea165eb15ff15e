#include "sfd_app/recorded.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>

#include "sfd/observer.hpp"
#include "sfd_app/csv.hpp"
#include "sfd_app/simulation.hpp"

namespace sfd::app {
namespace {

std::vector<std::size_t> columns(const std::vector<std::string>& header, const std::vector<std::string>& names,
                                 const std::string& file) {
  std::vector<std::size_t> idx;
  for (const auto& n : names) {
    std::size_t j = 0;
    while (j < header.size() && header[j] != n) ++j;
    if (j == header.size()) detail::raise(file, "no column named '", n, "'");
    idx.push_back(j);
  }
  return idx;
}

}  // namespace

RecordedSummary run_recorded(const Config& c, const std::filesystem::path& input, const std::filesystem::path& output,
                             const RecordedOptions& o) {
  const std::string file = input.string();
  if (Eigen::Index(o.u_columns.size()) != c.plant.nu())
    detail::raise("u columns", "the plant has ", c.plant.nu(), " input(s), ", o.u_columns.size(), " column(s) given");
  if (Eigen::Index(o.y_columns.size()) != c.plant.p())
    detail::raise("y columns", "the plant has ", c.plant.p(), " output(s), ", o.y_columns.size(), " column(s) given");
  std::ifstream in(input);
  if (!in) detail::raise(file, "cannot open file");
  std::string line;
  if (!std::getline(in, line)) detail::raise(file, "file is empty (expected a header row)");
  std::vector<std::string> header, cells;
  split_csv_line(line, header);
  const auto ui = columns(header, o.u_columns, file), yi = columns(header, o.y_columns, file),
             fi = columns(header, o.fault_columns, file);
  const bool timed = !o.time_column.empty();
  const std::size_t ti = timed ? columns(header, {o.time_column}, file).front() : 0;

  const auto model = nominal_model(c.plant);
  using Obs = Observer<double, Dynamic, Dynamic, Dynamic, Dynamic>;
  std::vector<Obs> observers;
  RecordedSummary sum;
  for (const auto& spec : c.observers) {
    observers.emplace_back(model, spec.gains);
    sum.observers.push_back(spec.name);
  }
  sum.rates.resize(observers.size());
  if (o.thresholds.size() != observers.size())
    detail::raise("threshold", o.thresholds.size(), " threshold(s) for ", observers.size(), " observer(s)");
  for (double t : o.thresholds)
    if (!std::isfinite(t) || t < 0) detail::raise("threshold", "must be finite and >= 0, got ", t);
  std::vector<MovingRms> rms(observers.size(), MovingRms(o.rms_window));

  if (output.has_parent_path()) std::filesystem::create_directories(output.parent_path());
  const std::filesystem::path tmp = output.string() + ".partial";
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> out(std::fopen(tmp.string().c_str(), "w"), &std::fclose);
  if (!out) detail::raise(output.string(), "cannot write file");
  std::fprintf(out.get(), "k%s", timed ? ",t" : "");
  for (const auto& spec : c.observers) {
    if (c.plant.p() == 1) {
      std::fprintf(out.get(), ",r_%s", spec.name.c_str());
    } else {
      for (Eigen::Index j = 0; j < c.plant.p(); ++j) std::fprintf(out.get(), ",r_%s_%ld", spec.name.c_str(), long(j + 1));
    }
  }
  std::fputc('\n', out.get());

  VectorXd u(c.plant.nu()), y(c.plant.p());
  std::vector<double> values(header.size());
  double t_prev = 0;
  std::size_t row = 1, k = 0;
  try {
    while (std::getline(in, line)) {
      ++row;
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      split_csv_line(line, cells);
      if (cells.size() != header.size())
        detail::raise(file + ":" + std::to_string(row), "has ", cells.size(), " cells, the header has ", header.size());
      auto value = [&](std::size_t j) {
        double v = 0;
        if (!parse_csv_number(cells[j], v))
          detail::raise(file + ":" + std::to_string(row), "column '", header[j], "': not a finite number: '", cells[j], "'");
        return v;
      };
      for (std::size_t i = 0; i < ui.size(); ++i) u(Eigen::Index(i)) = value(ui[i]);
      for (std::size_t i = 0; i < yi.size(); ++i) y(Eigen::Index(i)) = value(yi[i]);
      bool faulty = false;
      for (std::size_t j : fi) faulty = faulty || value(j) != 0.0;
      double t = 0;
      if (timed) {
        t = value(ti);
        if (k > 0 && std::abs((t - t_prev) - c.sample_time) > 1e-6 * c.sample_time + 1e-9 * std::abs(t))
          detail::raise(file + ":" + std::to_string(row), "column '", o.time_column, "': time step ", t - t_prev,
                        " s, the configuration's sample_time is ", c.sample_time, " s");
        t_prev = t;
      }
      // Shortest round-trip text (std::to_chars) is exact and much faster than printf("%.17g").
      char buf[32];
      auto put = [&](double v, bool comma) {
        if (comma) std::fputc(',', out.get());
        const auto res = std::to_chars(buf, buf + sizeof buf, v);
        std::fwrite(buf, 1, std::size_t(res.ptr - buf), out.get());
      };
      std::fprintf(out.get(), "%zu", k);
      if (timed) put(t, true);
      for (std::size_t i = 0; i < observers.size(); ++i) {
        const auto& r = observers[i].step(u, y);
        for (Eigen::Index j = 0; j < r.size(); ++j) put(r(j), true);
        const double evaluated = o.rms_window > 1 ? rms[i](r.norm()) : r.norm();
        if (k >= o.transient && !fi.empty()) {
          const bool alarm = evaluated > o.thresholds[i];
          auto& a = sum.rates[i];
          if (faulty) {
            ++a.faulty;
            a.missed += !alarm;
          } else {
            ++a.fault_free;
            a.false_alarms += alarm;
          }
        }
      }
      std::fputc('\n', out.get());
      ++k;
    }
    if (std::ferror(out.get())) detail::raise(output.string(), "write failed");
  } catch (...) {
    out.reset();
    std::filesystem::remove(tmp);  // nothing half-written is left looking complete
    throw;
  }
  if (std::fclose(out.release()) != 0) detail::raise(output.string(), "write failed");
  std::filesystem::rename(tmp, output);
  sum.rows = k;
  return sum;
}

}  // namespace sfd::app
