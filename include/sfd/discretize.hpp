#pragma once
/// \file discretize.hpp
/// Zero-order-hold sampling of a continuous-time linear block, so that a plant
/// described by its physics (docs/tutorial.md) becomes the discrete blocks sfd
/// works with. With u held constant over each sample of length T,
///   x' = A x + B u   becomes   x(k+1) = Ad x(k) + Bd u(k),
///   Ad = e^{AT},  Bd = ∫₀ᵀ e^{As} ds · B,
/// both read off one exponential: exp([A B; 0 0]·T) = [Ad Bd; 0 I].

#include <cmath>

#include <Eigen/LU>

#include "band.hpp"
#include "detail/checks.hpp"
#include "types.hpp"

namespace sfd {

/// The sampled block: x(k+1) = A x(k) + B u(k).
struct DiscreteBlock {
  MatrixXd A, B;
};

/// e^M by scaling and squaring with the diagonal Padé approximant of degree 6
/// (Golub & Van Loan, Matrix Computations, Alg. 11.3.1): M is scaled by 2^-s
/// until ‖M‖∞ ≤ 1/2, where that approximant is accurate to rounding, then
/// squared s times.
inline MatrixXd matrix_exponential(const MatrixXd& M) {
  const Eigen::Index n = M.rows();
  const double norm = n > 0 ? M.cwiseAbs().rowwise().sum().maxCoeff() : 0.0;
  const int s = norm > 0.5 ? int(std::ceil(std::log2(norm / 0.5))) : 0;
  const MatrixXd X0 = M / std::ldexp(1.0, s);
  const MatrixXd I = MatrixXd::Identity(n, n);
  MatrixXd X = X0, N = I + 0.5 * X0, D = I - 0.5 * X0;
  constexpr int q = 6;
  double c = 0.5;
  for (int k = 2; k <= q; ++k) {
    c *= double(q - k + 1) / double(k * (2 * q - k + 1));
    X = X0 * X;
    N += c * X;
    D += (k % 2 == 0 ? c : -c) * X;
  }
  MatrixXd E = D.partialPivLu().solve(N);
  for (int k = 0; k < s; ++k) E = E * E;
  return E;
}

/// Ad, Bd of `A` (n×n) and `B` (n×m) for sample time T [s]. Throws sfd::Error
/// for sizes that do not fit, non-finite entries or T ≤ 0.
inline DiscreteBlock zero_order_hold(const MatrixXd& A, const MatrixXd& B, double T) {
  const Eigen::Index n = A.rows(), m = B.cols();
  detail::check_matrix("A", A, n, n);
  detail::check_matrix("B", B, n, m);
  check_sample_time(T);
  MatrixXd M = MatrixXd::Zero(n + m, n + m);
  M.topLeftCorner(n, n) = A * T;
  M.topRightCorner(n, m) = B * T;
  const MatrixXd E = matrix_exponential(M);
  const DiscreteBlock d{E.topLeftCorner(n, n), E.topRightCorner(n, m)};
  detail::check_finite("A: sampled", d.A);  // e^{AT} overflows for a fast unstable A
  return d;
}

}  // namespace sfd
