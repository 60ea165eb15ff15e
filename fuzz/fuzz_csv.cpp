// Any bytes as a CSV: read_csv must return a table of finite numbers whose
// columns all have the header's length, or throw sfd::Error.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "sfd/error.hpp"
#include "sfd_app/csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    const auto table = sfd::app::read_csv(in, "table.csv");
    if (table.columns.size() != table.header.size()) std::abort();
    for (const auto& column : table.columns) {
      if (column.size() != table.rows()) std::abort();
      for (double v : column)
        if (!std::isfinite(v)) std::abort();
    }
  } catch (const sfd::Error&) {
  }
  return 0;
}
