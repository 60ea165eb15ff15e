#pragma once
/// \file batch_residual.hpp
/// The observer of observer.hpp for one output, as one recursion on
/// w = [x̂; z] over a whole record at a time:
///   r(k) = y(k) − c·w,   w ← Φ w + [B u(k); 0] + g y(k),
///   Φ = [Al − K4 C, K3; −K2 C, K1],  c = [Cᵀ; 0],  g = [K4; K2].
/// The same numbers as Observer::step (tested equal to 1e-12), for the loops
/// that filter long records or many candidate gains: B u(k) does not depend on
/// the gains and is given precomputed, and Φ has fixed size for 2 … 12 states.

#include <Eigen/Core>

#include "observer.hpp"
#include "types.hpp"

namespace sfd {

struct ResidualKernel {
  MatrixXd Phi;
  VectorXd c, g;
};

/// Throws sfd::Error unless C has one row and the gains fit (n states, one output).
template <int N, int P, int M>
ResidualKernel residual_kernel(const MatrixXd& Al, const MatrixXd& C, const ObserverGains<double, N, P, M>& G) {
  const Eigen::Index n = Al.rows(), m = G.K1.rows();
  if (C.rows() != 1) detail::raise("C", "the batch residual is for one output, C has ", C.rows(), " rows");
  G.validate(n, 1);
  ResidualKernel k;
  k.Phi.resize(n + m, n + m);
  k.Phi << Al - G.K4 * C, G.K3, -G.K2 * C, G.K1;
  k.c = VectorXd::Zero(n + m);
  k.c.head(n) = C.row(0).transpose();
  k.g.resize(n + m);
  k.g << G.K4.col(0), G.K2.col(0);
  return k;
}

namespace detail {

template <int S>
void residuals_fixed(const ResidualKernel& k, const Eigen::Ref<const MatrixXd>& Bu, const Eigen::Ref<const VectorXd>& y,
                     Eigen::Ref<VectorXd> out, Eigen::Ref<VectorXd> state) {
  const Eigen::Matrix<double, S, S> Phi = k.Phi;
  const Eigen::Matrix<double, S, 1> c = k.c, g = k.g;
  const Eigen::Index n = Bu.rows();
  Eigen::Matrix<double, S, 1> w = state, next;
  for (Eigen::Index i = 0; i < y.size(); ++i) {
    out(i) = y(i) - c.dot(w);
    next.noalias() = Phi * w;
    next += g * y(i);
    next.head(n) += Bu.col(i);
    w = next;
  }
  state = w;
}

}  // namespace detail

/// r(k) for every sample of y into `out` (sized by the caller), Bu the n ×
/// samples inputs B u(k), continuing from `state` (n + m entries: zero at the
/// start of a record) and leaving it at the end, so a long record can be
/// filtered in pieces. Allocates nothing up to 12 states.
inline void residuals(const ResidualKernel& k, const Eigen::Ref<const MatrixXd>& Bu,
                      const Eigen::Ref<const VectorXd>& y, Eigen::Ref<VectorXd> out, Eigen::Ref<VectorXd> state) {
  switch (k.Phi.rows()) {
    case 2: return detail::residuals_fixed<2>(k, Bu, y, out, state);
    case 3: return detail::residuals_fixed<3>(k, Bu, y, out, state);
    case 4: return detail::residuals_fixed<4>(k, Bu, y, out, state);
    case 5: return detail::residuals_fixed<5>(k, Bu, y, out, state);
    case 6: return detail::residuals_fixed<6>(k, Bu, y, out, state);
    case 7: return detail::residuals_fixed<7>(k, Bu, y, out, state);
    case 8: return detail::residuals_fixed<8>(k, Bu, y, out, state);
    case 9: return detail::residuals_fixed<9>(k, Bu, y, out, state);
    case 10: return detail::residuals_fixed<10>(k, Bu, y, out, state);
    case 11: return detail::residuals_fixed<11>(k, Bu, y, out, state);
    case 12: return detail::residuals_fixed<12>(k, Bu, y, out, state);
    default: break;
  }
  const Eigen::Index n = Bu.rows();
  VectorXd next(k.Phi.rows());  // beyond 12 states: one allocation per call
  for (Eigen::Index i = 0; i < y.size(); ++i) {
    out(i) = y(i) - k.c.dot(state);
    next.noalias() = k.Phi * state;
    next += k.g * y(i);
    next.head(n) += Bu.col(i);
    state = next;
  }
}

/// The same from zero state, for a whole record; allocates nothing up to 64 states.
inline void residuals(const ResidualKernel& k, const Eigen::Ref<const MatrixXd>& Bu,
                      const Eigen::Ref<const VectorXd>& y, Eigen::Ref<VectorXd> out) {
  const Eigen::Index s = k.Phi.rows();
  double room[64];
  if (s <= 64) {
    Eigen::Map<VectorXd> state(room, s);
    state.setZero();
    residuals(k, Bu, y, out, state);
  } else {
    VectorXd state = VectorXd::Zero(s);
    residuals(k, Bu, y, out, state);
  }
}

}  // namespace sfd
