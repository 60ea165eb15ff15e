#pragma once
/// \file state_space.hpp
/// A discrete-time LTI system (A, B, C, D) with run-time sizes, and the channels
/// whose frequency responses the design works with (docs/method.md §3, §4.4).

#include "error_dynamics.hpp"
#include "plant.hpp"

namespace sfd {

/// x(k+1) = A x + B w,  e(k) = C x + D w.  A n×n, B n×nw, C ne×n, D ne×nw.
template <typename Scalar_>
struct StateSpace {
  using Scalar = Scalar_;
  using Mat = Matrix<Scalar, Dynamic, Dynamic>;
  Mat A, B, C, D;

  /// Throws sfd::Error unless the sizes agree and all entries are finite.
  void validate() const {
    const auto n = A.rows();
    detail::check_matrix("A", A, n, n);
    detail::check_matrix("B", B, n, B.cols());
    detail::check_matrix("C", C, C.rows(), n);
    detail::check_matrix("D", D, C.rows(), B.cols());
  }
  /// The dual system (Aᵀ, Cᵀ, Bᵀ, Dᵀ): its response is the transpose, same norms.
  StateSpace transposed() const { return {A.transpose(), C.transpose(), B.transpose(), D.transpose()}; }
};

/// Gd: from d* to r, (Ã, B̃d, C̃, D̃d).
template <typename Scalar>
StateSpace<Scalar> disturbance_channel(const ErrorDynamics<Scalar>& e) {
  return {e.A, e.Bd, e.C, e.Dd};
}

/// Gf: from f to r, (Ã, B̃f, C̃, D̃f).
template <typename Scalar>
StateSpace<Scalar> fault_channel(const ErrorDynamics<Scalar>& e) {
  return {e.A, e.Bf, e.C, e.Df};
}

/// Gyd*: the plant's own transfer from d* to y, (Al, Bd*, C, Dd*) (docs/method.md §4.4).
template <typename Scalar, typename Dims>
StateSpace<Scalar> plant_disturbance_channel(const NominalModel<Scalar, Dims>& m) {
  return {m.Al, m.Bd, m.C, m.Dd};
}

/// Gyf: the plant's own transfer from f to y, (Al, Bf, C, Df) (docs/method.md §4.4).
template <typename Scalar, typename Dims>
StateSpace<Scalar> plant_fault_channel(const NominalModel<Scalar, Dims>& m) {
  return {m.Al, m.Bf, m.C, m.Df};
}

}  // namespace sfd
