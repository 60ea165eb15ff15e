#pragma once
/// \file stability.hpp
/// Spectral radius ρ(A): the observer's error dynamics are stable iff ρ(Ã) < 1.

#include <Eigen/Eigenvalues>

#include "detail/checks.hpp"
#include "types.hpp"

namespace sfd {

/// max |λ_i(A)| for a square, finite A. Throws sfd::Error otherwise.
template <typename Derived>
typename Derived::RealScalar spectral_radius(const Eigen::MatrixBase<Derived>& A) {
  using Scalar = typename Derived::Scalar;
  detail::check_matrix("A", A, A.rows(), A.rows());
  if (A.rows() == 0) return 0;
  Eigen::EigenSolver<Matrix<Scalar, Dynamic, Dynamic>> es(A.eval(), /*computeEigenvectors=*/false);
  if (es.info() != Eigen::Success) detail::raise("A", "eigenvalue iteration did not converge");
  return es.eigenvalues().cwiseAbs().maxCoeff();
}

}  // namespace sfd
