#pragma once
/// \file log_reader.hpp
/// The rows of a recorded log as a plant's samples: u(k), y(k), the optional
/// ground-truth fault columns and time stamps, by column name, each row checked.
/// sfd-simulate --recorded, sfd-calibrate and sfd-monitor read logs through it,
/// so they take the same files with the same options.

#include <memory>
#include <string>
#include <vector>

#include "sfd/types.hpp"
#include "sfd_app/config.hpp"
#include "sfd_app/csv.hpp"
#include "sfd_app/line_source.hpp"

namespace sfd::app {

/// Which columns hold what. Empty u or y columns: the columns a simulation
/// writes (input_columns, output_columns).
struct LogColumns {
  std::vector<std::string> u_columns, y_columns;
  std::vector<std::string> fault_columns;  ///< optional ground truth, one channel each: non-zero means faulty
  std::string time_column;                 ///< optional: checked to advance by sample_time
  double time_tolerance = 0.01;            ///< a time step may differ from sample_time by this fraction of it
  DecimalMark decimal = DecimalMark::Auto;
};

class LogReader {
 public:
  /// Reads the header and finds the columns. Throws sfd::Error for a column
  /// count that does not fit the plant, a missing column (listing those found)
  /// or a tolerance outside (0, 1).
  LogReader(const Config& config, LineSource& lines, const std::string& source, const LogColumns& columns);

  /// The next row; false at the end. Throws sfd::Error naming source, line and
  /// column for a cell that is not a finite number, a wrong cell count, or a
  /// time step off sample_time by more than the tolerance. After an error the
  /// reader goes on with the next row (a time step is then measured from the
  /// row that failed), so a caller may skip bad rows.
  bool next();

  double t() const { return t_; }  ///< the time column, or k·T without one
  const VectorXd& u() const { return u_; }
  const VectorXd& y() const { return y_; }
  const std::vector<bool>& active() const { return active_; }  ///< per fault column
  std::size_t rows() const { return rows_; }                   ///< rows read so far, good ones
  bool timed() const { return timed_; }
  std::string where() const { return reader_.where(); }
  const CsvReader& csv() const { return reader_; }

 private:
  const Config& config_;
  CsvReader reader_;
  LogColumns columns_;
  std::vector<std::size_t> ui_, yi_, fi_;
  std::size_t ti_ = 0;
  bool timed_ = false, have_prev_ = false;
  std::vector<std::string> cells_;
  VectorXd u_, y_;
  std::vector<bool> active_;
  double t_ = 0, t_prev_ = 0;
  std::size_t rows_ = 0;
};

}  // namespace sfd::app
