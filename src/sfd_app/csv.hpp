#pragma once
/// \file csv.hpp
/// Minimal numeric CSV for the apps: read named columns with errors naming row
/// and column; written through an OutputFile, so no half-written file is left.

#include <cstdio>
#include <filesystem>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "sfd_app/line_source.hpp"

namespace sfd::app {

/// A numeric table with a header row.
struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<double>> columns;  ///< columns[j][row]

  /// Index of column `name`; throws sfd::Error naming `field` if absent.
  std::size_t column_index(const std::string& name, const std::string& field) const;
  std::size_t rows() const { return columns.empty() ? 0 : columns.front().size(); }
};

/// How a CSV writes its numbers' decimal mark. Auto: decided by the first cell
/// read that holds a comma: with ';' or tab between cells, a comma is the mark
/// if that cell reads as a number only with it ("0,25"), as loggers set to a
/// European locale write; else a point.
enum class DecimalMark { Auto, Point, Comma };

/// "auto", "point" or "comma"; throws sfd::Error naming `field` for anything else.
DecimalMark decimal_mark(const std::string& text, const std::string& field);

/// A delimited text table read row by row, in the dialects loggers write:
/// the delimiter is the one of ',', ';' and tab that the header line uses most
/// (outside quotes); a field may be quoted ("a,b", with "" for a quote); blank
/// lines and lines starting with '#' are skipped; fields are trimmed of blanks;
/// a UTF-8 byte order mark before the header is dropped.
class CsvReader {
 public:
  /// Reads up to the header. Throws sfd::Error if there is none.
  CsvReader(LineSource& lines, std::string source, DecimalMark decimal = DecimalMark::Auto);
  CsvReader(std::istream& in, std::string source, DecimalMark decimal = DecimalMark::Auto);

  const std::vector<std::string>& header() const { return header_; }
  char delimiter() const { return delimiter_; }

  /// A cell of the row last read as a finite number, in the file's decimal mark
  /// (Auto decides on the first cell with a comma). Throws sfd::Error naming
  /// the row and column, with a hint at --decimal where the other mark would read it.
  double number(const std::vector<std::string>& cells, std::size_t column);
  bool decimal_comma() const { return decimal_ == DecimalMark::Comma; }

  /// The next data row, as many cells as the header has; false at the end.
  /// Throws sfd::Error naming "SOURCE:LINE" for another cell count or an
  /// unterminated quote.
  bool next(std::vector<std::string>& cells);

  /// "SOURCE:LINE" of the row last read.
  std::string where() const;

  /// Index of column `name`. Throws sfd::Error naming `field` and listing the columns found.
  std::size_t column(const std::string& name, const std::string& field) const;

 private:
  void read_header();
  bool next_line(std::string& line);
  void split(const std::string& line, std::vector<std::string>& cells) const;

  std::unique_ptr<LineSource> owned_;
  LineSource& lines_;
  std::string source_;
  DecimalMark decimal_;
  std::vector<std::string> header_;
  char delimiter_ = ',';
  std::size_t line_ = 0;
};

/// Parses a cell as a finite number (shortest round-trip text, decimal or
/// exponent form); false for anything else, NaN and infinities included.
/// With `comma`, the decimal mark is ',' instead of '.'.
bool parse_csv_number(const std::string& cell, double& value, bool comma = false);

/// A cell as quoted in a message: at most 40 characters, control bytes as '?'.
std::string excerpt(const std::string& cell);
/// A message that quotes a file (a JSON parser's "last read: ..."): control bytes as '?'.
std::string printable(std::string text);

/// For a column option's value that joins names with ',' or ';' ("s0,s1": one
/// word to the command line), the hint " ('s0,s1' is one name: give several as
/// separate words, OPTION s0 s1)"; empty if it joins none.
std::string separate_words_hint(const std::string& name, const std::string& option);

/// Reads a comma-separated file with a header row; every cell must be a finite
/// number. Throws sfd::Error ("FILE:ROW: column NAME: ...") on any bad cell.
CsvTable read_csv(const std::filesystem::path& path);

/// read_csv on a stream; `source` names it in messages.
CsvTable read_csv(std::istream& in, const std::string& source);

/// CSV rows written one cell at a time: numbers in their shortest text that
/// reads back to the same double (exact, and much faster than "%.17g").
class CsvRowWriter {
 public:
  explicit CsvRowWriter(std::FILE* out) : out_(out) {}
  void text(const std::string& cell);
  void number(double v);
  void index(std::size_t k);
  void end_row();

 private:
  void separate();
  std::FILE* out_;
  bool first_ = true;
};

/// Writes header + columns (all of equal length) to `path` through an
/// OutputFile (output_file.hpp): complete or not at all; "-" is stdout.
void write_csv(const std::filesystem::path& path, const std::vector<std::string>& header,
               const std::vector<const std::vector<double>*>& columns);

}  // namespace sfd::app
