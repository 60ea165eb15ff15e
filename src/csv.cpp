#include "sfd_app/csv.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>
#include <system_error>
#include <utility>
#include <istream>

#include "sfd/error.hpp"
#include "sfd_app/output_file.hpp"

namespace sfd::app {
namespace {

/// 'a', 'b', 'c': the columns of a header, for a message.
/// The header's names for an error message: at most the first 20, each cut
/// to 40 characters with control bytes shown as '?' (a header of 10^6 columns,
/// or of binary, must not become a megabyte-long line on a terminal).
/// Whether a header cell reads as a column name: letters, digits, spaces and
/// _ . - + ( ) [ ] / % , or UTF-8 (units such as deg or um), at most 64 bytes.
/// A first row with any other cell is not quoted in a message: the file may not
/// be a CSV table at all (a configuration names its signal files, and a message
/// must not show the first line of whatever file it names).
bool reads_as_name(const std::string& cell) {
  if (cell.size() > 64) return false;
  for (char ch : cell) {
    const auto c = static_cast<unsigned char>(ch);
    if (!(std::isalnum(c) || c >= 0x80 || std::string_view(" _.-+()[]/%,").find(ch) != std::string_view::npos)) return false;
  }
  return true;
}

std::string quoted_list(const std::vector<std::string>& header) {
  for (const std::string& cell : header)
    if (!reads_as_name(cell))
      return "a first row of " + std::to_string(header.size()) +
             " cell(s) that are not column names, not quoted: is the file a CSV table?";
  constexpr std::size_t shown = 20;
  std::string found;
  for (std::size_t j = 0; j < header.size() && j < shown; ++j) found += (found.empty() ? "'" : ", '") + excerpt(header[j]) + "'";
  if (header.size() > shown) found += " and " + std::to_string(header.size() - shown) + " more";
  return found;
}

/// The header's delimiter: the most frequent of ',', ';' and tab outside quotes (',' if none).
char sniff_delimiter(const std::string& line) {
  std::size_t count[3] = {0, 0, 0};
  bool quoted = false;
  for (char ch : line) {
    if (ch == '"') quoted = !quoted;
    else if (!quoted) count[0] += ch == ',', count[1] += ch == ';', count[2] += ch == '\t';
  }
  const char candidates[3] = {',', ';', '\t'};
  std::size_t best = 0;
  for (std::size_t i = 1; i < 3; ++i)
    if (count[i] > count[best]) best = i;
  return candidates[best];
}

bool blank(char ch, char delimiter) { return (ch == ' ' || ch == '\t' || ch == '\r') && ch != delimiter; }

}  // namespace

DecimalMark decimal_mark(const std::string& text, const std::string& field) {
  if (text == "auto") return DecimalMark::Auto;
  if (text == "point") return DecimalMark::Point;
  if (text == "comma") return DecimalMark::Comma;
  detail::raise(field, "must be auto, point or comma, got '", excerpt(text), "'");
}

CsvReader::CsvReader(std::istream& in, std::string source, DecimalMark decimal)
    : owned_(std::make_unique<StreamLines>(in, source)), lines_(*owned_), source_(std::move(source)), decimal_(decimal) {
  read_header();
}

CsvReader::CsvReader(LineSource& lines, std::string source, DecimalMark decimal)
    : lines_(lines), source_(std::move(source)), decimal_(decimal) {
  read_header();
}

void CsvReader::read_header() {
  std::string line;
  if (!next_line(line)) detail::raise(source_, "no header row (the file is empty or only comments)");
  delimiter_ = sniff_delimiter(line);
  if (decimal_ == DecimalMark::Comma && delimiter_ == ',')
    detail::raise(source_, "the header is split at ',', so ',' cannot be the decimal mark (--decimal comma)");
  split(line, header_);
}

double CsvReader::number(const std::vector<std::string>& cells, std::size_t j) {
  const std::string& cell = cells[j];
  double v = 0;
  if (decimal_ == DecimalMark::Auto && cell.find(',') != std::string::npos) {  // the first cell that can tell
    const bool comma_only = delimiter_ != ',' && !parse_csv_number(cell, v) && parse_csv_number(cell, v, true);
    decimal_ = comma_only ? DecimalMark::Comma : DecimalMark::Point;
  }
  const bool comma = decimal_ == DecimalMark::Comma;
  if (parse_csv_number(cell, v, comma)) return v;
  const bool other = parse_csv_number(cell, v, !comma);
  detail::raise(where(), "column '", header_[j], "': not a finite number: '", excerpt(cell), "'",
                other ? comma ? " (it reads with a decimal point: --decimal point)"
                              : " (it reads with a decimal comma: --decimal comma)"
                      : "");
}

bool CsvReader::next_line(std::string& line) {
  while (lines_.next_line(line)) {
    ++line_;
    if (line_ == 1 && line.compare(0, 3, "\xEF\xBB\xBF") == 0) line.erase(0, 3);  // a UTF-8 byte order mark
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    return true;
  }
  return false;
}

void CsvReader::split(const std::string& line, std::vector<std::string>& cells) const {
  // Cells are assigned in place: their buffers are reused from row to row.
  std::size_t count = 0, i = 0;
  const std::size_t n = line.size();
  auto next_cell = [&]() -> std::string& {
    if (count == cells.size()) cells.emplace_back();
    std::string& c = cells[count++];
    c.clear();
    return c;
  };
  while (true) {
    while (i < n && blank(line[i], delimiter_)) ++i;
    std::string& cell = next_cell();
    if (i < n && line[i] == '"') {  // quoted: up to the closing quote, "" is a quote
      ++i;
      while (true) {
        if (i >= n) detail::raise(where(), "a quoted field is not closed on its line");
        if (line[i] == '"') {
          if (i + 1 < n && line[i + 1] == '"') cell += '"', i += 2;
          else {
            ++i;
            break;
          }
        } else {
          cell += line[i++];
        }
      }
      while (i < n && blank(line[i], delimiter_)) ++i;
      if (i < n && line[i] != delimiter_) detail::raise(where(), "text after the closing quote of field ", count);
    } else {
      const std::size_t stop = line.find(delimiter_, i);
      const std::size_t end = stop == std::string::npos ? n : stop;
      std::size_t last = end;
      while (last > i && blank(line[last - 1], delimiter_)) --last;
      cell.assign(line, i, last - i);
      i = end;
    }
    if (i >= n) break;
    ++i;  // the delimiter
  }
  cells.resize(count);
}

bool CsvReader::next(std::vector<std::string>& cells) {
  std::string line;
  if (!next_line(line)) return false;
  split(line, cells);
  if (cells.size() != header_.size())
    detail::raise(where(), "has ", cells.size(), " cells, the header has ", header_.size());
  return true;
}

std::string CsvReader::where() const { return source_ + ":" + std::to_string(line_); }

namespace {

// The column called `name`, or npos; a name the header gives twice is ambiguous and refused.
std::size_t unique_column(const std::vector<std::string>& header, const std::string& name, const std::string& field,
                          const std::string& source) {
  std::size_t found = std::string::npos;
  for (std::size_t j = 0; j < header.size(); ++j) {
    if (header[j] != name) continue;
    if (found != std::string::npos)
      detail::raise(field, "column '", printable(name), "' appears twice in ", source, " (columns ", found + 1, " and ",
                    j + 1, "): which one is meant is not known; rename one");
    found = j;
  }
  return found;
}

}  // namespace

std::size_t CsvReader::column(const std::string& name, const std::string& field) const {
  if (const auto j = unique_column(header_, name, field, source_); j != std::string::npos) return j;
  const std::string found = quoted_list(header_);
  const char* shown = delimiter_ == '\t' ? "tab" : delimiter_ == ';' ? "';'" : "','";
  detail::raise(field, "no column named '", name, "' in ", source_, " (columns found, split at ", shown, ": ", found,
                ")", separate_words_hint(name, field));
}

std::string separate_words_hint(const std::string& name, const std::string& option) {
  if (name.find_first_of(",;") == std::string::npos) return {};
  std::string spaced = name;
  for (char& ch : spaced)
    if (ch == ',' || ch == ';') ch = ' ';
  return " ('" + name + "' is one name: give several as separate words, " + option + " " + spaced + ")";
}

std::string printable(std::string text) {
  for (char& ch : text)
    if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f) ch = '?';
  return text;
}

std::string excerpt(const std::string& cell) {
  const std::string out = printable(cell.substr(0, 40));
  return cell.size() > 40 ? out + "..." : out;
}

bool parse_csv_number(const std::string& s, double& v, bool comma) {
  if (s.empty()) return false;
  if (comma) {
    if (s.find('.') != std::string::npos) return false;  // no thousands separators: "1.000,5" is not read
    thread_local std::string pointed;
    pointed = s;
    for (char& ch : pointed)
      if (ch == ',') ch = '.';
    return parse_csv_number(pointed, v, false);
  }
  const char* first = s.data() + (s[0] == '+');  // from_chars rejects a leading '+'
  const auto [end, ec] = std::from_chars(first, s.data() + s.size(), v);
  return ec == std::errc() && end == s.data() + s.size() && std::isfinite(v);
}

std::size_t CsvTable::column_index(const std::string& name, const std::string& field) const {
  if (const auto j = unique_column(header, name, field, "the file"); j != std::string::npos) return j;
  detail::raise(field, "no column named '", name, "' (columns found: ", quoted_list(header), ")");
}

CsvTable read_csv(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) detail::raise(path.string(), "cannot open file");
  return read_csv(in, path.string());
}

CsvTable read_csv(std::istream& in, const std::string& source) {
  CsvReader reader(in, source);
  CsvTable t;
  t.header = reader.header();
  t.columns.resize(t.header.size());
  std::vector<std::string> cells;
  while (reader.next(cells))
    for (std::size_t j = 0; j < cells.size(); ++j) t.columns[j].push_back(reader.number(cells, j));
  return t;
}

void CsvRowWriter::separate() {
  if (!first_) std::fputc(',', out_);
  first_ = false;
}

void CsvRowWriter::text(const std::string& cell) {
  separate();
  std::fputs(cell.c_str(), out_);
}

void CsvRowWriter::number(double v) {
  separate();
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  std::fwrite(buf, 1, std::size_t(res.ptr - buf), out_);
}

void CsvRowWriter::index(std::size_t k) {
  separate();
  std::fprintf(out_, "%zu", k);
}

void CsvRowWriter::end_row() {
  std::fputc('\n', out_);
  first_ = true;
}

void write_csv(const std::filesystem::path& path, const std::vector<std::string>& header,
               const std::vector<const std::vector<double>*>& columns) {
  const std::size_t rows = columns.empty() ? 0 : columns.front()->size();
  for (const auto* c : columns)
    if (c->size() != rows) detail::raise(path.string(), "internal: columns of unequal length");
  OutputFile out(path);
  CsvRowWriter w(out.stream());
  for (const auto& h : header) w.text(h);
  w.end_row();
  for (std::size_t i = 0; i < rows; ++i) {
    for (const auto* c : columns) w.number((*c)[i]);
    w.end_row();
  }
  out.commit();
}

}  // namespace sfd::app
