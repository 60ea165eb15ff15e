#include "sfd_app/records.hpp"

#include <cmath>

namespace sfd::app {

nlohmann::json rows(const MatrixXd& M) {
  nlohmann::json j = nlohmann::json::array();
  for (Eigen::Index r = 0; r < M.rows(); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index c = 0; c < M.cols(); ++c) row.push_back(M(r, c));
    j.push_back(row);
  }
  return j;
}

nlohmann::json extremum_record(const BandExtremum& e) {
  nlohmann::json j = {{"value", std::isfinite(e.value) ? nlohmann::json(e.value) : nlohmann::json()},
                      {"omega", e.omega},
                      {"certified", e.certified}};
  if (e.status == ExtremumStatus::Unstable) j["status"] = "unstable";
  if (e.status == ExtremumStatus::Infinite) j["status"] = "infinite";
  return j;
}

nlohmann::json error_dynamics_record(const ErrorDynamics<double>& e, double sample_time) {
  return {{"A", rows(e.A)}, {"Bd", rows(e.Bd)}, {"Bf", rows(e.Bf)}, {"C", rows(e.C)},
          {"Dd", rows(e.Dd)}, {"Df", rows(e.Df)}, {"dt", sample_time}};
}

}  // namespace sfd::app
