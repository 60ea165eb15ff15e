#pragma once
/// \file multi_output_residual.hpp
/// The observer of observer.hpp for any number p of outputs, over a whole
/// record at a time, and the exact gradient, with respect to the gains, of a
/// loss L that depends on the residuals (the detection design for p > 1):
///   r(k) = y(k) − C̃ w(k),   w(k+1) = Φ w(k) + [B u(k); 0] + G y(k),
///   Φ = [Al − K4 C, K3; −K2 C, K1],  C̃ = [C 0],  G = [K4; K2],  w(0) = 0.
/// With λ(k) = ∂L/∂r(k), the adjoint μ(k) = Φᵀ μ(k+1) − C̃ᵀ λ(k) from the end
/// (μ beyond the last sample is 0) gives dL = Σ_k μ(k+1)ᵀ (dΦ w(k) + dG y(k)):
///   ∂L/∂Φ = Σ_k μ(k+1) w(k)ᵀ,   ∂L/∂G = Σ_k μ(k+1) y(k)ᵀ,
/// which Φ's and G's blocks carry to K1 … K4 (docs/method.md §6.1).

#include <Eigen/Core>

#include "observer.hpp"
#include "types.hpp"

namespace sfd {

/// Φ, C̃ and G of the recursion above; n is the base model's state count.
struct OutputKernel {
  MatrixXd Phi, C, G;
  Eigen::Index n = 0;
};

/// Throws sfd::Error unless the gains fit (Al's n states, C's p outputs).
inline OutputKernel output_kernel(const MatrixXd& Al, const MatrixXd& C, const DynamicGains& g) {
  const Eigen::Index n = Al.rows(), m = g.K1.rows(), p = C.rows();
  g.validate(n, p);
  OutputKernel k;
  k.n = n;
  k.Phi.resize(n + m, n + m);
  k.Phi << Al - g.K4 * C, g.K3, -g.K2 * C, g.K1;
  k.C = MatrixXd::Zero(p, n + m);
  k.C.leftCols(n) = C;
  k.G.resize(n + m, p);
  k.G << g.K4, g.K2;
  return k;
}

/// The residuals R (p × samples, column k = r(k)) for the outputs Y (p ×
/// samples) and the inputs Bu (n × samples, column k = B u(k)); W, if given,
/// gets the states (n + m × samples, column k = w(k)) that the gradient needs.
/// R and W are resized.
inline void output_residuals(const OutputKernel& k, const MatrixXd& Bu, const MatrixXd& Y, MatrixXd& R,
                             MatrixXd* W = nullptr) {
  const Eigen::Index s = k.Phi.rows(), K = Y.cols();
  R.resize(Y.rows(), K);
  if (W) W->resize(s, K);
  VectorXd w = VectorXd::Zero(s), next(s);
  for (Eigen::Index i = 0; i < K; ++i) {
    if (W) W->col(i) = w;
    R.col(i).noalias() = Y.col(i) - k.C * w;
    next.noalias() = k.Phi * w;
    next.noalias() += k.G * Y.col(i);
    next.head(k.n) += Bu.col(i);
    w = next;
  }
}

/// ∂L/∂Φ and ∂L/∂G, summed over records.
struct KernelGradient {
  MatrixXd Phi, G;
  void reset(const OutputKernel& k) {
    Phi = MatrixXd::Zero(k.Phi.rows(), k.Phi.cols());
    G = MatrixXd::Zero(k.G.rows(), k.G.cols());
  }
};

/// Adds one record's ∂L/∂Φ and ∂L/∂G to `out`, for the states W that
/// output_residuals gave with Y and the residuals' cotangents Lambda (p ×
/// samples, column k = ∂L/∂r(k)). `mu` is scratch (n + m × samples).
inline void add_kernel_gradient(const OutputKernel& k, const MatrixXd& W, const MatrixXd& Y, const MatrixXd& Lambda,
                                KernelGradient& out, MatrixXd& mu) {
  const Eigen::Index s = k.Phi.rows(), K = Y.cols();
  if (K < 2) return;  // no sample's state depends on the gains
  mu.resize(s, K);  // column k holds μ(k); μ(0) is not needed
  VectorXd next = VectorXd::Zero(s);  // μ(k + 1)
  for (Eigen::Index i = K - 1; i >= 1; --i) {
    mu.col(i).noalias() = k.Phi.transpose() * next;
    mu.col(i).noalias() -= k.C.transpose() * Lambda.col(i);
    next = mu.col(i);
  }
  // Σ_{k=0}^{K−2} μ(k+1) w(k)ᵀ and μ(k+1) y(k)ᵀ, as two products.
  out.Phi.noalias() += mu.rightCols(K - 1) * W.leftCols(K - 1).transpose();
  out.G.noalias() += mu.rightCols(K - 1) * Y.leftCols(K - 1).transpose();
}

/// ∂L/∂K1 … ∂L/∂K4 from ∂L/∂Φ and ∂L/∂G (sizes of the gains, C the plant's p × n).
inline DynamicGains gains_gradient(const KernelGradient& d, const MatrixXd& C, Eigen::Index n) {
  const Eigen::Index m = d.Phi.rows() - n;
  DynamicGains g;
  g.K1 = d.Phi.bottomRightCorner(m, m);
  g.K2 = d.G.bottomRows(m) - d.Phi.bottomLeftCorner(m, n) * C.transpose();
  g.K3 = d.Phi.topRightCorner(n, m);
  g.K4 = d.G.topRows(n) - d.Phi.topLeftCorner(n, n) * C.transpose();
  return g;
}

}  // namespace sfd
