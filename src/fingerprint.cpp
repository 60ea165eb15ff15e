#include "sfd_app/fingerprint.hpp"

#include <cstdint>
#include <cstdio>

namespace sfd::app {

std::string fingerprint(const std::string& text) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  char out[17];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h));
  return out;
}

std::string plant_fingerprint(const Plant& plant, double sample_time) {
  const auto model = nominal_model(plant);
  std::string text;
  char entry[40];
  auto add = [&](const char* name, const MatrixXd& M) {
    std::snprintf(entry, sizeof entry, "%s %lldx%lld:", name, static_cast<long long>(M.rows()),
                  static_cast<long long>(M.cols()));
    text += entry;
    for (Eigen::Index i = 0; i < M.rows(); ++i)
      for (Eigen::Index j = 0; j < M.cols(); ++j) {
        std::snprintf(entry, sizeof entry, " %.17g", M(i, j) == 0 ? 0.0 : M(i, j));  // -0 as 0
        text += entry;
      }
    text += '\n';
  };
  add("Al", model.Al);
  add("B", model.B);
  add("C", model.C);
  std::snprintf(entry, sizeof entry, "T %.17g\n", sample_time);
  return fingerprint(text + entry);
}

}  // namespace sfd::app
