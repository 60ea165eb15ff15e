#pragma once
/// \file pole_placement.hpp
/// Observer pole placement for one output: L such that eig(A − L c) is a given
/// set (docs/method.md §4.5). Orthogonal reduction of the dual pair (Aᵀ, cᵀ) to
/// controller-Hessenberg form, then the free first row from the eigenvector
/// conditions of the remaining rows — no characteristic polynomial, no
/// Ackermann formula.

#include <algorithm>
#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/Householder>
#include <Eigen/LU>

#include "balance.hpp"
#include "detail/checks.hpp"
#include "stability.hpp"
#include "types.hpp"

namespace sfd {

enum class PlacementStatus {
  Placed,           ///< eig(A − L c) matches the request to `tolerance`
  Inaccurate,       ///< placed, but the realised poles are off by more than the tolerance
  NotObservable,    ///< (A, c) has a mode c cannot see: no L can move it
};

struct PlacementResult {
  MatrixXd L;                       ///< n × 1
  Eigen::VectorXcd realised;        ///< eig(A − L c)
  double max_pole_error = 0;        ///< max over requested poles of the distance to the nearest realised one
  PlacementStatus status = PlacementStatus::Placed;
  std::string message;
};

namespace detail {

/// For each requested λ, the distance to the nearest realised eigenvalue.
inline double pole_mismatch(const Eigen::VectorXcd& requested, const Eigen::VectorXcd& realised) {
  double worst = 0;
  std::vector<bool> used(std::size_t(realised.size()), false);
  for (Eigen::Index i = 0; i < requested.size(); ++i) {
    double best = std::numeric_limits<double>::infinity();
    Eigen::Index at = -1;
    for (Eigen::Index j = 0; j < realised.size(); ++j) {
      if (used[std::size_t(j)]) continue;
      const double d = std::abs(requested(i) - realised(j));
      if (d < best) best = d, at = j;
    }
    if (at >= 0) used[std::size_t(at)] = true;
    worst = std::max(worst, best);
  }
  return worst;
}

}  // namespace detail

/// L (n×1) with eig(A − L c) = poles, for a row c (1×n). `poles` must be closed
/// under conjugation and pairwise distinct. Throws sfd::Error for bad sizes,
/// non-finite input, a non-conjugate set. Reports NotObservable (with L empty)
/// when a subdiagonal of the Hessenberg form vanishes (relative 1e-12).
inline PlacementResult place_observer_poles(const MatrixXd& A, const MatrixXd& c, const Eigen::VectorXcd& poles,
                                            double tolerance = 1e-5) {
  const Eigen::Index n = A.rows();
  detail::check_matrix("A", A, n, n);
  detail::check_matrix("c", c, 1, n);
  if (poles.size() != n) detail::raise("poles", "expected ", n, " poles, got ", poles.size());
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!std::isfinite(poles(i).real()) || !std::isfinite(poles(i).imag()))
      detail::raise("poles", "pole ", i, " is not finite");
    if (std::abs(poles(i).imag()) > 0 && detail::pole_mismatch(poles.segment(i, 1).conjugate(), poles) >
                                              1e-12 * (1 + std::abs(poles(i))))
      detail::raise("poles", "pole ", i, " = ", poles(i).real(), "+", poles(i).imag(), "j has no conjugate in the set");
  }
  PlacementResult res;
  // On the balanced pair (D⁻¹AD, cD) (balance.hpp): the same poles, and the
  // relative tests below keep their meaning for entries from 1e-8 to 1e8.
  // Dual pair (F, g) = ((D⁻¹AD)ᵀ, (cD)ᵀ): place eig(F − g kᵀ), then L = D k.
  const Balanced<double> bal = balance<double>(A, {}, c);
  const VectorXd& d = bal.d;
  const MatrixXd F = bal.A.transpose();
  VectorXd g = bal.C.transpose();
  const double gnorm = g.norm(), scale = std::max(1.0, F.norm());
  if (gnorm <= 1e-14 * scale) {
    res.status = PlacementStatus::NotObservable;
    res.message = "the output row c is zero";
    return res;
  }
  // Householder P with P g = β e1, then Hessenberg reduction of P F P (which fixes e1).
  VectorXd essential(std::max<Eigen::Index>(n - 1, 0));
  double tau = 0, beta = 0;
  g.makeHouseholder(essential, tau, beta);
  MatrixXd P = MatrixXd::Identity(n, n);
  VectorXd workspace(n);
  P.applyHouseholderOnTheLeft(essential, tau, workspace.data());
  MatrixXd H = P * F * P.transpose();
  MatrixXd Q = P.transpose();  // F = Q H Qᵀ so far
  if (n > 2) {
    Eigen::HessenbergDecomposition<MatrixXd> hd(H);
    const MatrixXd Q2 = hd.matrixQ();
    H = hd.matrixH();
    Q = Q * Q2;
  }
  for (Eigen::Index j = 1; j < n; ++j)
    if (std::abs(H(j, j - 1)) <= 1e-12 * scale) {
      res.status = PlacementStatus::NotObservable;
      res.message = "(A, c) is not observable: " + std::to_string(n - j) + " mode(s) cannot be moved";
      return res;
    }
  // In these coordinates the input is β e1, so only the first row r of
  // H − e1 rᵀ is free. For each λ, rows 2…n fix the eigenvector x (x_n = 1,
  // solved upwards); row 1 then requires r·x = H(0,:)·x − λ x_1. Conjugate
  // pairs give one real and one imaginary equation.
  using C = std::complex<double>;
  MatrixXd M(n, n);
  VectorXd rhs(n);
  Eigen::Index row = 0;
  std::vector<bool> done(std::size_t(n), false);
  for (Eigen::Index i = 0; i < n; ++i) {
    if (done[std::size_t(i)]) continue;
    const C lambda = poles(i);
    Eigen::VectorXcd x(n);
    x(n - 1) = 1;
    for (Eigen::Index j = n - 1; j >= 1; --j) {
      // Row j: H(j, j−1) x_{j−1} + (H(j,j) − λ) x_j + Σ_{l>j} H(j,l) x_l = 0.
      C s = (H(j, j) - lambda) * x(j);
      for (Eigen::Index l = j + 1; l < n; ++l) s += H(j, l) * x(l);
      x(j - 1) = -s / H(j, j - 1);
    }
    x /= x.norm();
    C target = -lambda * x(0);
    for (Eigen::Index l = 0; l < n; ++l) target += H(0, l) * x(l);
    const bool complex = std::abs(lambda.imag()) > 0;
    M.row(row) = x.real().transpose();
    rhs(row++) = target.real();
    if (complex) {
      M.row(row) = x.imag().transpose();
      rhs(row++) = target.imag();
      // Mark the conjugate as handled.
      for (Eigen::Index j = i + 1; j < n; ++j)
        if (!done[std::size_t(j)] && std::abs(poles(j) - std::conj(lambda)) <= 1e-12 * (1 + std::abs(lambda))) {
          done[std::size_t(j)] = true;
          break;
        }
    }
    done[std::size_t(i)] = true;
  }
  const Eigen::FullPivLU<MatrixXd> lu(M);
  if (!lu.isInvertible()) {
    res.status = PlacementStatus::Inaccurate;
    res.message = "the requested poles are repeated or too close together to place";
    return res;
  }
  const VectorXd r = lu.solve(rhs);
  // H − e1 rᵀ = Qᵀ (F − g kᵀ) Q with g = Q β e1 ⇒ kᵀ = rᵀ Qᵀ / β.
  res.L = d.asDiagonal() * (Q * r / beta);
  res.realised = eigenvalues(A - res.L * c);
  res.max_pole_error = detail::pole_mismatch(poles, res.realised);
  if (res.max_pole_error > tolerance * (1 + poles.cwiseAbs().maxCoeff())) {
    res.status = PlacementStatus::Inaccurate;
    res.message = "realised poles are off by " + std::to_string(res.max_pole_error);
  }
  return res;
}

}  // namespace sfd
