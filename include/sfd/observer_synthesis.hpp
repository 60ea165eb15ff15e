#pragma once
/// \file observer_synthesis.hpp
/// Gains from closed-loop poles (docs/method.md §4.5): with A_aug = [Al −K3; 0 K1],
/// C_aug = [C 0] and L_aug = [K4; −K2], Ã = A_aug − L_aug C_aug, so placing the
/// poles of the pair (A_aug, C_aug) gives K2 and K4 for a chosen K3.

#include <cmath>
#include <cstdint>
#include <string>

#include <Eigen/SVD>

#include "balance.hpp"
#include "noise.hpp"
#include "observer.hpp"
#include "plant.hpp"
#include "pole_placement.hpp"
#include "stability.hpp"

namespace sfd {

/// True when every eigenvalue λ of A has rank [λI − A; C] = n (PBH test), with
/// the smallest singular value above `tol`·max(1, ‖A‖), on the balanced pair
/// (D⁻¹AD, CD): observability does not change, the scale of ‖A‖ then means something.
inline bool is_observable(const MatrixXd& A_in, const MatrixXd& C_in, double tol = 1e-9) {
  const Eigen::Index n = A_in.rows();
  if (n == 0) return true;
  const Balanced<double> bal = balance<double>(A_in, {}, C_in);
  const MatrixXd& A = bal.A;
  const MatrixXd& C = bal.C;
  const Eigen::VectorXcd lambda = eigenvalues(A);
  const double scale = std::max(1.0, A.norm());
  for (Eigen::Index i = 0; i < n; ++i) {
    Eigen::MatrixXcd M(n + C.rows(), n);
    M.topRows(n) = lambda(i) * Eigen::MatrixXcd::Identity(n, n) - A.cast<std::complex<double>>();
    M.bottomRows(C.rows()) = C.cast<std::complex<double>>();
    // (divide and conquer: the same singular values, ten times faster than Jacobi at 100+ states)
    const auto sv = Eigen::BDCSVD<Eigen::MatrixXcd>(M).singularValues();
    if (sv(n - 1) <= tol * scale) return false;
  }
  return true;
}

/// Gains realised from requested closed-loop poles.
struct RealisedGains {
  DynamicGains gains;
  PlacementResult placement;
};

/// K2, K4 such that eig(Ã) = poles, for the given K1 and K3 (one output only).
/// Throws sfd::Error for p ≠ 1 or bad sizes.
template <typename Dims>
RealisedGains gains_from_poles(const NominalModel<double, Dims>& model, const MatrixXd& K1, const MatrixXd& K3,
                               const Eigen::VectorXcd& poles) {
  const Eigen::Index n = model.Al.rows(), m = K1.rows();
  if (model.C.rows() != 1) detail::raise("C", "pole placement needs one measured output, the plant has ", model.C.rows());
  detail::check_matrix("K1", K1, m, m);
  detail::check_matrix("K3", K3, n, m);
  MatrixXd A_aug = MatrixXd::Zero(n + m, n + m);
  A_aug.topLeftCorner(n, n) = model.Al;
  A_aug.topRightCorner(n, m) = -K3;
  A_aug.bottomRightCorner(m, m) = K1;
  MatrixXd C_aug = MatrixXd::Zero(1, n + m);
  C_aug.leftCols(n) = model.C;
  RealisedGains out;
  out.placement = place_observer_poles(A_aug, C_aug, poles);
  out.gains.K1 = K1;
  out.gains.K3 = K3;
  if (out.placement.L.rows() != n + m) return out;  // not placed: no L to split
  out.gains.K4 = out.placement.L.topRows(n);
  out.gains.K2 = -out.placement.L.bottomRows(m);
  return out;
}

/// Throws sfd::Error unless (Al, C) is observable: every observer design needs it.
template <typename Dims>
void check_observable(const NominalModel<double, Dims>& model) {
  if (!is_observable(model.Al, model.C))
    detail::raise("plant", "(Al, C) is not observable: some mode of the base model never reaches y, so no observer "
                           "can assign its poles");
}

/// A seeded K3 (entries uniform on [−0.5, 0.5)) for which (A_aug, C_aug) is
/// observable, so that every pole can be placed. Throws sfd::Error when no
/// K3 works (then a mode of (Al, C) is unobservable).
template <typename Dims>
MatrixXd choose_K3(const NominalModel<double, Dims>& model, const MatrixXd& K1, std::uint64_t seed) {
  const Eigen::Index n = model.Al.rows(), m = K1.rows();
  check_observable(model);
  UniformNoise rng(seed);
  for (int attempt = 0; attempt < 20; ++attempt) {
    MatrixXd K3(n, m);
    for (Eigen::Index j = 0; j < m; ++j)
      for (Eigen::Index i = 0; i < n; ++i) K3(i, j) = rng(-0.5, 0.5);
    MatrixXd A_aug = MatrixXd::Zero(n + m, n + m);
    A_aug.topLeftCorner(n, n) = model.Al;
    A_aug.topRightCorner(n, m) = -K3;
    A_aug.bottomRightCorner(m, m) = K1;
    MatrixXd C_aug = MatrixXd::Zero(model.C.rows(), n + m);
    C_aug.leftCols(n) = model.C;
    if (is_observable(A_aug, C_aug)) return K3;
  }
  detail::raise("K3", "found no K3 that makes the augmented pair observable");
}

}  // namespace sfd
