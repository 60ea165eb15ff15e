#include "sfd_app/log_reader.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

#include "sfd/error.hpp"
#include "sfd_app/simulation.hpp"

namespace sfd::app {

LogReader::LogReader(const Config& c, LineSource& lines, const std::string& source, const LogColumns& columns)
    : config_(c), reader_(lines, source, columns.decimal), columns_(columns) {
  if (columns_.u_columns.empty()) columns_.u_columns = input_columns(c);
  if (columns_.y_columns.empty()) columns_.y_columns = output_columns(c);
  auto joined = [](const std::vector<std::string>& names, const char* option) {
    for (const auto& n : names)
      if (auto hint = separate_words_hint(n, option); !hint.empty()) return hint;
    return std::string();
  };
  if (Eigen::Index(columns_.u_columns.size()) != c.plant.nu())
    detail::raise("u columns", "the plant has ", c.plant.nu(), " input(s), ", columns_.u_columns.size(),
                  " column(s) given", joined(columns_.u_columns, "--u-columns"));
  if (Eigen::Index(columns_.y_columns.size()) != c.plant.p())
    detail::raise("y columns", "the plant has ", c.plant.p(), " output(s), ", columns_.y_columns.size(),
                  " column(s) given", joined(columns_.y_columns, "--y-columns"));
  if (!(columns_.time_tolerance > 0 && columns_.time_tolerance < 1))
    detail::raise("time tolerance", "must lie in (0, 1) (a fraction of sample_time), got ", columns_.time_tolerance);
  auto find = [&](const std::vector<std::string>& names, const char* option) {
    std::vector<std::size_t> idx;
    for (const auto& n : names) idx.push_back(reader_.column(n, option));
    return idx;
  };
  ui_ = find(columns_.u_columns, "--u-columns");
  yi_ = find(columns_.y_columns, "--y-columns");
  fi_ = find(columns_.fault_columns, "--fault-columns");
  timed_ = !columns_.time_column.empty();
  if (timed_) ti_ = reader_.column(columns_.time_column, "--time-column");
  u_.resize(c.plant.nu());
  y_.resize(c.plant.p());
  active_.assign(fi_.size(), false);
}

bool LogReader::next() {
  if (!reader_.next(cells_)) return false;
  for (std::size_t i = 0; i < ui_.size(); ++i) u_(Eigen::Index(i)) = reader_.number(cells_, ui_[i]);
  for (std::size_t i = 0; i < yi_.size(); ++i) y_(Eigen::Index(i)) = reader_.number(cells_, yi_[i]);
  to_model_units(config_, y_);  // a log holds what the sensors measured
  for (std::size_t j = 0; j < fi_.size(); ++j) active_[j] = reader_.number(cells_, fi_[j]) != 0.0;
  const double T = config_.sample_time;
  t_ = timed_ ? reader_.number(cells_, ti_) : double(rows_) * T;
  if (timed_ && have_prev_) {
    const double step = t_ - t_prev_, from = t_prev_;
    t_prev_ = t_;  // the next step is measured from this row, whether or not it passes
    if (!(std::abs(step - T) <= columns_.time_tolerance * T)) {
      // Float32 time stamps lose resolution as t grows: off by a few of their steps
      // is the stamp's rounding, not a lost sample, and the message says so.
      const float f = float(t_);
      const double ulp = double(std::nextafter(f, std::numeric_limits<float>::infinity())) - double(f);
      char hint[200] = "";
      if (std::abs(step - T) <= 4 * ulp)
        std::snprintf(hint, sizeof hint,
                      "; float32 time stamps have a resolution of %.3g s at t = %.6g s, so this is their rounding: "
                      "--time-tolerance %.2g admits it",
                      ulp, t_, std::min(0.5, std::ceil(100 * 4 * ulp / T) / 100));
      char msg[520];
      std::snprintf(msg, sizeof msg,
                    "column '%s': time step %.9g s (from %.12g to %.12g), the configuration's sample_time is "
                    "%.9g s: off by %.3g %%, more than the tolerance of %.3g %% (--time-tolerance)%s",
                    columns_.time_column.c_str(), step, from, t_, T, 100 * std::abs(step - T) / T,
                    100 * columns_.time_tolerance, hint);
      detail::raise(reader_.where(), msg);
    }
  }
  t_prev_ = t_;
  have_prev_ = true;
  ++rows_;
  return true;
}

}  // namespace sfd::app
