#pragma once
/// \file error_dynamics.hpp
/// The augmented error system of docs/method.md §3 (paper eqs 16–17): with ξ = [X − x̂; z],
///   ξ(k+1) = Ã ξ + B̃d d* + B̃f f,   r(k) = C̃ ξ + D̃d d* + D̃f f.

#include "observer.hpp"
#include "plant.hpp"
#include "state_space.hpp"

namespace sfd {

/// The LTI system from (d*, f) to the residual r; sizes are run-time
/// (n+m states, n+1+q disturbance inputs, nf fault inputs, p outputs).
template <typename Scalar_>
struct ErrorDynamics {
  using Scalar = Scalar_;
  using Mat = Matrix<Scalar, Dynamic, Dynamic>;
  Mat A;   ///< Ã  = [Al − K4 C, −K3; K2 C, K1]
  Mat Bd;  ///< B̃d = [Bd* − K4 Dd*; K2 Dd*]
  Mat Bf;  ///< B̃f = [Bf − K4 Df; K2 Df]
  Mat C;   ///< C̃  = [C 0]
  Mat Dd;  ///< D̃d = Dd*
  Mat Df;  ///< D̃f = Df

  Eigen::Index states() const { return A.rows(); }
};

/// Builds Ã, B̃d, B̃f, C̃, D̃d, D̃f from the base-zone model and the gains.
/// Throws sfd::Error if the gains do not fit the model.
template <typename Scalar, typename Dims, int N, int P, int M>
ErrorDynamics<Scalar> error_dynamics(const NominalModel<Scalar, Dims>& model,
                                     const ObserverGains<Scalar, N, P, M>& g) {
  const Eigen::Index n = model.Al.rows(), p = model.C.rows(), m = g.m();
  g.validate(n, p);
  const Eigen::Index nd = model.Bd.cols(), nf = model.Bf.cols();
  ErrorDynamics<Scalar> s;
  s.A.resize(n + m, n + m);
  s.A.topLeftCorner(n, n) = model.Al - g.K4 * model.C;
  s.A.topRightCorner(n, m) = -g.K3;
  s.A.bottomLeftCorner(m, n) = g.K2 * model.C;
  s.A.bottomRightCorner(m, m) = g.K1;
  s.Bd.resize(n + m, nd);
  s.Bd.topRows(n) = model.Bd - g.K4 * model.Dd;
  s.Bd.bottomRows(m) = g.K2 * model.Dd;
  s.Bf.resize(n + m, nf);
  s.Bf.topRows(n) = model.Bf - g.K4 * model.Df;
  s.Bf.bottomRows(m) = g.K2 * model.Df;
  s.C.setZero(p, n + m);
  s.C.leftCols(n) = model.C;
  s.Dd = model.Dd;
  s.Df = model.Df;
  return s;
}

/// Gd: from d* to r, (Ã, B̃d, C̃, D̃d), sampled every T.
template <typename Scalar>
StateSpace<Scalar> disturbance_channel(const ErrorDynamics<Scalar>& e, double sample_time) {
  return {e.A, e.Bd, e.C, e.Dd, sample_time};
}

/// Gf: from f to r, (Ã, B̃f, C̃, D̃f), sampled every T.
template <typename Scalar>
StateSpace<Scalar> fault_channel(const ErrorDynamics<Scalar>& e, double sample_time) {
  return {e.A, e.Bf, e.C, e.Df, sample_time};
}

/// Gyd*: the plant's own transfer from d* to y, (Al, Bd*, C, Dd*) (docs/method.md §4.4).
template <typename Scalar, typename Dims>
StateSpace<Scalar> plant_disturbance_channel(const NominalModel<Scalar, Dims>& m, double sample_time) {
  return {m.Al, m.Bd, m.C, m.Dd, sample_time};
}

/// Gyf: the plant's own transfer from f to y, (Al, Bf, C, Df) (docs/method.md §4.4).
template <typename Scalar, typename Dims>
StateSpace<Scalar> plant_fault_channel(const NominalModel<Scalar, Dims>& m, double sample_time) {
  return {m.Al, m.Bf, m.C, m.Df, sample_time};
}

}  // namespace sfd
