#pragma once
// The gain-space search variables shared by the designs (private to sfd::design):
// x = [K2; K3; K4], each column-major; K1 is held, or carried by other variables.

#include <algorithm>

#include "sfd/observer.hpp"
#include "sfd/types.hpp"

namespace sfd::design::detail {

/// How many entries K2 (m × p), K3 (n × m) and K4 (n × p) have together.
inline Eigen::Index gain_variable_count(Eigen::Index n, Eigen::Index m, Eigen::Index p) { return m * p + n * m + n * p; }

/// Writes K2, K3, K4 (or their derivatives) in x's order from `out` on.
inline void put_gains(const MatrixXd& K2, const MatrixXd& K3, const MatrixXd& K4, double* out) {
  out = std::copy(K2.data(), K2.data() + K2.size(), out);
  out = std::copy(K3.data(), K3.data() + K3.size(), out);
  std::copy(K4.data(), K4.data() + K4.size(), out);
}

/// The gains that x's first gain_variable_count(n, K1's size, p) entries stand for, with K1.
inline DynamicGains gains_at(const double* x, MatrixXd K1, Eigen::Index n, Eigen::Index p) {
  const Eigen::Index m = K1.rows();
  DynamicGains g;
  g.K1 = std::move(K1);
  g.K2 = Eigen::Map<const MatrixXd>(x, m, p);
  g.K3 = Eigen::Map<const MatrixXd>(x + m * p, n, m);
  g.K4 = Eigen::Map<const MatrixXd>(x + m * p + n * m, n, p);
  return g;
}

}  // namespace sfd::design::detail
