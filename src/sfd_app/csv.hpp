#pragma once
/// \file csv.hpp
/// Minimal numeric CSV for the apps: read named columns with errors naming row
/// and column; write through a temporary file so no half-written file is left.

#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

namespace sfd::app {

/// A numeric table with a header row.
struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<double>> columns;  ///< columns[j][row]

  /// Index of column `name`; throws sfd::Error naming `field` if absent.
  std::size_t column_index(const std::string& name, const std::string& field) const;
  std::size_t rows() const { return columns.empty() ? 0 : columns.front().size(); }
};

/// Splits one CSV line at commas into `cells`, each trimmed of blanks.
void split_csv_line(const std::string& line, std::vector<std::string>& cells);

/// Parses a cell as a finite number (shortest round-trip text, decimal or
/// exponent form); false for anything else, NaN and infinities included.
bool parse_csv_number(const std::string& cell, double& value);

/// Reads a comma-separated file with a header row; every cell must be a finite
/// number. Throws sfd::Error ("FILE:ROW: column NAME: ...") on any bad cell.
CsvTable read_csv(const std::filesystem::path& path);

/// read_csv on a stream; `source` names it in messages.
CsvTable read_csv(std::istream& in, const std::string& source);

/// Writes header + columns (all of equal length) to `path` atomically: the data
/// go to a temporary file in the same folder, renamed on success.
void write_csv(const std::filesystem::path& path, const std::vector<std::string>& header,
               const std::vector<const std::vector<double>*>& columns);

/// Writes text to `path` through a temporary file renamed on success.
void write_file_atomically(const std::filesystem::path& path, const std::string& text);

}  // namespace sfd::app
