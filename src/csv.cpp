#include "sfd_app/csv.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "sfd/error.hpp"

namespace sfd::app {
namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream is(line);
  while (std::getline(is, cell, ',')) {
    const auto b = cell.find_first_not_of(" \t\r");
    const auto e = cell.find_last_not_of(" \t\r");
    cells.push_back(b == std::string::npos ? std::string() : cell.substr(b, e - b + 1));
  }
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

}  // namespace

std::size_t CsvTable::column_index(const std::string& name, const std::string& field) const {
  for (std::size_t j = 0; j < header.size(); ++j)
    if (header[j] == name) return j;
  detail::raise(field, "no column named '", name, "'");
}

CsvTable read_csv(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) detail::raise(path.string(), "cannot open file");
  CsvTable t;
  std::string line;
  if (!std::getline(in, line)) detail::raise(path.string(), "file is empty (expected a header row)");
  t.header = split(line);
  t.columns.resize(t.header.size());
  std::size_t row = 1;
  while (std::getline(in, line)) {
    ++row;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const auto cells = split(line);
    if (cells.size() != t.header.size())
      detail::raise(path.string() + ":" + std::to_string(row), "has ", cells.size(), " cells, the header has ",
                    t.header.size());
    for (std::size_t j = 0; j < cells.size(); ++j) {
      const std::string& c = cells[j];
      char* end = nullptr;
      errno = 0;
      const double v = std::strtod(c.c_str(), &end);
      if (c.empty() || end != c.c_str() + c.size() || errno == ERANGE || !std::isfinite(v))
        detail::raise(path.string() + ":" + std::to_string(row), "column '", t.header[j],
                      "': not a finite number: '", c, "'");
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
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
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
  std::filesystem::rename(tmp, path);
}

void write_file_atomically(const std::filesystem::path& path, const std::string& text) {
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  const std::filesystem::path tmp = path.string() + ".partial";
  std::FILE* f = std::fopen(tmp.string().c_str(), "w");
  if (!f) detail::raise(path.string(), "cannot write file");
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  if (std::fclose(f) != 0 || !ok) {
    std::filesystem::remove(tmp);
    detail::raise(path.string(), "write failed");
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace sfd::app
