#pragma once
/// \file stability.hpp
/// Eigenvalues and spectral radius ρ(A): the observer's error dynamics are
/// stable iff ρ(Ã) < 1. Both balance A first (balance.hpp), so a badly scaled
/// matrix gives the eigenvalues of the matrix, not of its rounding.

#include <complex>

#include <Eigen/Eigenvalues>

#include "balance.hpp"
#include "detail/checks.hpp"
#include "types.hpp"

namespace sfd {

/// ρ within this of 1 counts as on the unit circle. Eigenvalues on the circle,
/// computed in double, land on either side of it: up to 3.3e-13 away for
/// 4x4 similarities V diag(R(θ), ·) V⁻¹, V = I + 0.5·random (a quarter of them
/// inside). Nearer than this, "stable" could be rounding; peaks there exceed 1e10.
inline constexpr double circle_tolerance = 1e-10;

/// ρ < 1 − circle_tolerance: stable by a margin that rounding cannot erase.
inline bool strictly_stable(double spectral_radius) { return spectral_radius < 1 - circle_tolerance; }

/// Throws sfd::Error unless 0 < rho_max ≤ 1 − circle_tolerance (a design's stability margin).
inline void check_rho_max(double rho_max) {
  if (!(rho_max > 0 && rho_max < 1)) detail::raise("rho_max", "must lie in (0, 1), got ", rho_max);
  if (!strictly_stable(rho_max))
    detail::raise("rho_max", "must be <= 1 - 1e-10 (nearer to 1, stability cannot be told from rounding), got 1 - ",
                  1 - rho_max);
}

/// Eigenvalues of a square, finite A (balanced first). Throws sfd::Error otherwise.
template <typename Derived>
Matrix<std::complex<typename Derived::RealScalar>, Dynamic, 1> eigenvalues(const Eigen::MatrixBase<Derived>& A) {
  using Scalar = typename Derived::Scalar;
  using Mat = Matrix<Scalar, Dynamic, Dynamic>;
  detail::check_matrix("A", A, A.rows(), A.rows());
  if (A.rows() == 0) return {};
  Eigen::EigenSolver<Mat> es(balance<Scalar>(A.eval()).A, /*computeEigenvectors=*/false);
  if (es.info() != Eigen::Success) detail::raise("A", "eigenvalue iteration did not converge");
  return es.eigenvalues();
}

/// max |λ_i(A)| for a square, finite A. Throws sfd::Error otherwise.
template <typename Derived>
typename Derived::RealScalar spectral_radius(const Eigen::MatrixBase<Derived>& A) {
  const auto lambda = eigenvalues(A);
  return lambda.size() > 0 ? lambda.cwiseAbs().maxCoeff() : 0;
}

}  // namespace sfd
