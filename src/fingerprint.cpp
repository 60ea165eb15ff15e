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

namespace {

void add_matrix(std::string& text, const char* name, const MatrixXd& M) {
  char entry[40];
  std::snprintf(entry, sizeof entry, "%s %lldx%lld:", name, static_cast<long long>(M.rows()),
                static_cast<long long>(M.cols()));
  text += entry;
  for (Eigen::Index i = 0; i < M.rows(); ++i)
    for (Eigen::Index j = 0; j < M.cols(); ++j) {
      std::snprintf(entry, sizeof entry, " %.17g", M(i, j) == 0 ? 0.0 : M(i, j));  // -0 as 0
      text += entry;
    }
  text += '\n';
}

}  // namespace

std::string plant_fingerprint(const Plant& plant, double sample_time) {
  const auto model = nominal_model(plant);
  std::string text;
  add_matrix(text, "Al", model.Al);
  add_matrix(text, "B", model.B);
  add_matrix(text, "C", model.C);
  char entry[40];
  std::snprintf(entry, sizeof entry, "T %.17g\n", sample_time);
  return fingerprint(text + entry);
}

std::string gains_fingerprint(const DynamicGains& g) {
  std::string text;
  add_matrix(text, "K1", g.K1);
  add_matrix(text, "K2", g.K2);
  add_matrix(text, "K3", g.K3);
  add_matrix(text, "K4", g.K4);
  return fingerprint(text);
}

}  // namespace sfd::app
