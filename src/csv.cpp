#include "sfd_app/csv.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include "sfd/error.hpp"

namespace sfd::app {
void split_csv_line(const std::string& line, std::vector<std::string>& cells) {
  cells.clear();
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    const std::size_t stop = comma == std::string::npos ? line.size() : comma;
    const auto b = line.find_first_not_of(" \t\r", start);
    const auto e = line.find_last_not_of(" \t\r", stop == 0 ? 0 : stop - 1);
    cells.push_back(b == std::string::npos || b >= stop || e < b ? std::string() : line.substr(b, e - b + 1));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
}

bool parse_csv_number(const std::string& s, double& v) {
  if (s.empty()) return false;
  const char* first = s.data() + (s[0] == '+');  // from_chars rejects a leading '+'
  const auto [end, ec] = std::from_chars(first, s.data() + s.size(), v);
  return ec == std::errc() && end == s.data() + s.size() && std::isfinite(v);
}

std::size_t CsvTable::column_index(const std::string& name, const std::string& field) const {
  for (std::size_t j = 0; j < header.size(); ++j)
    if (header[j] == name) return j;
  detail::raise(field, "no column named '", name, "'");
}

CsvTable read_csv(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) detail::raise(path.string(), "cannot open file");
  return read_csv(in, path.string());
}

CsvTable read_csv(std::istream& in, const std::string& source) {
  CsvTable t;
  std::string line;
  if (!std::getline(in, line)) detail::raise(source, "file is empty (expected a header row)");
  split_csv_line(line, t.header);
  t.columns.resize(t.header.size());
  std::size_t row = 1;
  std::vector<std::string> cells;
  while (std::getline(in, line)) {
    ++row;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    split_csv_line(line, cells);
    if (cells.size() != t.header.size())
      detail::raise(source + ":" + std::to_string(row), "has ", cells.size(), " cells, the header has ",
                    t.header.size());
    for (std::size_t j = 0; j < cells.size(); ++j) {
      double v = 0;
      if (!parse_csv_number(cells[j], v))
        detail::raise(source + ":" + std::to_string(row), "column '", t.header[j],
                      "': not a finite number: '", cells[j], "'");
      t.columns[j].push_back(v);
    }
  }
  return t;
}

void write_csv(const std::filesystem::path& path, const std::vector<std::string>& header,
               const std::vector<const std::vector<double>*>& columns) {
  const std::size_t rows = columns.empty() ? 0 : columns.front()->size();
  for (const auto* c : columns)
    if (c->size() != rows) detail::raise(path.string(), "internal: columns of unequal length");
  std::error_code ec;
  if (path.has_parent_path() && (std::filesystem::create_directories(path.parent_path(), ec), ec))
    detail::raise(path.string(), "cannot create directory ", path.parent_path().string(), ": ", ec.message());
  const std::filesystem::path tmp = path.string() + ".partial";
  {
    std::FILE* f = std::fopen(tmp.string().c_str(), "w");
    if (!f) detail::raise(path.string(), "cannot write file");
    for (std::size_t j = 0; j < header.size(); ++j) std::fprintf(f, "%s%s", j ? "," : "", header[j].c_str());
    std::fputc('\n', f);
    for (std::size_t i = 0; i < rows; ++i) {
      for (std::size_t j = 0; j < columns.size(); ++j) std::fprintf(f, "%s%.17g", j ? "," : "", (*columns[j])[i]);
      std::fputc('\n', f);
    }
    const bool ok = std::ferror(f) == 0;
    if (std::fclose(f) != 0 || !ok) {
      std::filesystem::remove(tmp);
      detail::raise(path.string(), "write failed");
    }
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    const std::string why = ec.message();
    std::filesystem::remove(tmp, ec);
    detail::raise(path.string(), "cannot write file: ", why);
  }
}

void write_file_atomically(const std::filesystem::path& path, const std::string& text) {
  std::error_code ec;
  if (path.has_parent_path() && (std::filesystem::create_directories(path.parent_path(), ec), ec))
    detail::raise(path.string(), "cannot create directory ", path.parent_path().string(), ": ", ec.message());
  const std::filesystem::path tmp = path.string() + ".partial";
  std::FILE* f = std::fopen(tmp.string().c_str(), "w");
  if (!f) detail::raise(path.string(), "cannot write file");
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  if (std::fclose(f) != 0 || !ok) {
    std::filesystem::remove(tmp);
    detail::raise(path.string(), "write failed");
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    const std::string why = ec.message();
    std::filesystem::remove(tmp, ec);
    detail::raise(path.string(), "cannot write file: ", why);
  }
}

}  // namespace sfd::app
