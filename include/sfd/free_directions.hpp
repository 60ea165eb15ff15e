#pragma once
/// \file free_directions.hpp
/// The free directions of a model, {v : Al v = v}: the states a pole at z = 1
/// lets drift (a motor's angle). RecentredObserver moves the estimate's drift
/// along them out of the state (docs/method.md §4.8).

#include <cmath>

#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>

#include "types.hpp"

namespace sfd {

/// V spans {v : Al v = v}; W = (VᵀV)⁻¹Vᵀ, so W V = I. V is the identity in k of its
/// rows, and entries within 1e-12 of 0 or ±1 are made exactly that: the
/// usual free direction, a column of Al that is a unit vector (an angle that
/// integrates a speed), comes out as that unit vector exactly.
struct FreeDirections {
  MatrixXd V, W;
  Eigen::Index count() const { return V.cols(); }
};

inline FreeDirections free_directions(const MatrixXd& Al) {
  const Eigen::Index n = Al.rows();
  FreeDirections f;
  f.V.resize(n, 0);
  f.W.resize(0, n);
  if (n == 0) return f;
  const Eigen::JacobiSVD<MatrixXd> svd(Al - MatrixXd::Identity(n, n), Eigen::ComputeFullV);
  const double tol = 1e-10 * std::max(1.0, Al.cwiseAbs().maxCoeff());
  Eigen::Index k = 0;
  while (k < n && svd.singularValues()(n - 1 - k) <= tol) ++k;
  if (k == 0) return f;
  // Echelon form: the identity in k pivot rows (chosen by a pivoted QR of Vᵀ), so that
  // separate integrators come out as separate unit vectors.
  const MatrixXd basis = svd.matrixV().rightCols(k);
  const Eigen::ColPivHouseholderQR<MatrixXd> qr(basis.transpose());
  MatrixXd pivot_rows(k, k);
  for (Eigen::Index j = 0; j < k; ++j) pivot_rows.row(j) = basis.row(qr.colsPermutation().indices()(j));
  f.V = basis * pivot_rows.inverse();
  for (Eigen::Index j = 0; j < k; ++j)
    for (Eigen::Index i = 0; i < n; ++i) {
      double& x = f.V(i, j);
      if (std::abs(x) < 1e-12) x = 0;
      else if (std::abs(std::abs(x) - 1) < 1e-12) x = x > 0 ? 1 : -1;
    }
  f.W = (f.V.transpose() * f.V).inverse() * f.V.transpose();
  return f;
}

}  // namespace sfd
