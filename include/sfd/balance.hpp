#pragma once
/// \file balance.hpp
/// Diagonal balancing (Parlett & Reinsch's iteration, radix 2): a similarity
/// D⁻¹ A D, D = diag(d), that makes row i and column i of A about equally
/// large. A matrix with entries from 1e-8 to 1e8 loses most of its digits in a
/// Hessenberg reduction or an eigenvalue iteration; its balanced form does not.
/// The d_i are powers of two, so the similarity is exact in floating point:
/// eigenvalues and transfer functions are unchanged, only rounding improves.

#include <cmath>

#include "types.hpp"

namespace sfd {

/// A balanced system: the scaling d and D⁻¹AD, D⁻¹B, CD.
template <typename Scalar>
struct Balanced {
  Matrix<Scalar, Dynamic, 1> d;
  Matrix<Scalar, Dynamic, Dynamic> A, B, C;
};

/// Balances A. B (n×·) and C (·×n) may be given (or empty) so that the system
/// [D⁻¹AD, D⁻¹B; CD, ·] is balanced as a whole, as for a frequency response;
/// an empty one stays empty. Entries must be finite. Zero rows or columns are left alone.
template <typename Scalar>
Balanced<Scalar> balance(const Matrix<Scalar, Dynamic, Dynamic>& A, const Matrix<Scalar, Dynamic, Dynamic>& B = {},
                         const Matrix<Scalar, Dynamic, Dynamic>& C = {}) {
  using std::abs;
  const Eigen::Index n = A.rows();
  Balanced<Scalar> out{Matrix<Scalar, Dynamic, 1>::Ones(n), A, B, C};
  Matrix<Scalar, Dynamic, Dynamic>& M = out.A;  // D⁻¹ A D as it is built
  const bool with_b = B.rows() == n, with_c = C.cols() == n;
  Matrix<Scalar, Dynamic, 1> row_extra = with_b ? Matrix<Scalar, Dynamic, 1>(B.cwiseAbs().rowwise().sum())
                                                : Matrix<Scalar, Dynamic, 1>::Zero(n);
  Matrix<Scalar, Dynamic, 1> col_extra = with_c ? Matrix<Scalar, Dynamic, 1>(C.cwiseAbs().colwise().sum().transpose())
                                                : Matrix<Scalar, Dynamic, 1>::Zero(n);
  // Each accepted step lowers the sum of the norms by 5 %; 200 sweeps cover
  // any finite scaling range of double (2^±1024) many times over.
  for (int sweep = 0; sweep < 200; ++sweep) {
    bool changed = false;
    for (Eigen::Index i = 0; i < n; ++i) {
      Scalar c = col_extra(i), r = row_extra(i);
      for (Eigen::Index j = 0; j < n; ++j)
        if (j != i) {
          c += abs(M(j, i));
          r += abs(M(i, j));
        }
      if (c == 0 || r == 0 || !std::isfinite(double(c + r))) continue;
      // Scaling column i by f and row i by 1/f turns (c, r) into (c f, r / f).
      Scalar f = 1;
      while (c * f * f < r / 2 && f < Scalar(0x1p500)) f *= 2;
      while (c * f * f > 2 * r && f > Scalar(0x1p-500)) f /= 2;
      if (c * f + r / f >= Scalar(0.95) * (c + r)) continue;
      M.col(i) *= f;
      M.row(i) /= f;
      if (with_b) out.B.row(i) /= f;
      if (with_c) out.C.col(i) *= f;
      col_extra(i) *= f;
      row_extra(i) /= f;
      out.d(i) *= f;
      changed = true;
    }
    if (!changed) break;
  }
  return out;
}

}  // namespace sfd
