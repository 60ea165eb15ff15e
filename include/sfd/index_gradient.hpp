#pragma once
/// \file index_gradient.hpp
/// Derivatives of the indices by the gains K2, K3, K4 (K1 held: it carries the assigned
/// zeros), for gradient searches in the gain space (docs/method.md §4.6).
///
/// At one frequency, G(z) = C̃ (zI − Ã)⁻¹ B̃ + D̃ with z = e^{jωT}, and φ = ‖G‖_F² is
/// smooth in the gains: with Y = (zI − Ã)⁻¹ B̃ and W = C̃ (zI − Ã)⁻¹,
///   dφ = 2 Re tr(Y Gᴴ W dÃ) + 2 Re tr(Gᴴ W dB̃),
/// and Ã, B̃ are affine in the gains (error_dynamics.hpp). H∞,F and H−,F are extrema of
/// ‖G‖_F over a band; where the extremal frequency is unique and inside the band or at
/// its edge, their derivative is that of ‖G(ω*)‖_F at the fixed ω* (Danskin), so
///   ∇ log J = ∇φ_d(ω_d) / (2 φ_d) − ∇φ_f(ω_f) / (2 φ_f).
/// Where two frequencies tie, J is not differentiable; this is one element of its
/// Clarke subdifferential, which is what a nonsmooth quasi-Newton search needs.

#include <complex>
#include <cmath>

#include <Eigen/Dense>

#include "error_dynamics.hpp"
#include "observer.hpp"
#include "plant.hpp"

namespace sfd {

/// A derivative by the searched gains, in their shapes.
struct GainGradient {
  MatrixXd K2, K3, K4;

  GainGradient& operator+=(const GainGradient& o) {
    K2 += o.K2, K3 += o.K3, K4 += o.K4;
    return *this;
  }
  GainGradient& operator*=(double s) {
    K2 *= s, K3 *= s, K4 *= s;
    return *this;
  }
};

/// φ = ‖G(e^{jωT})‖_F² of the disturbance channel (B̃d, D̃d; `disturbance`) or the fault
/// channel (B̃f, D̃f), and its gradient by K2, K3, K4. Sizes as in error_dynamics().
inline double frobenius_gradient(const DynamicModel& model, const ErrorDynamics<double>& e, bool disturbance,
                                 double omega, double sample_time, GainGradient& gradient) {
  using Complex = std::complex<double>;
  const Eigen::Index n = model.Al.rows(), N = e.A.rows(), m = N - n;
  const MatrixXd& Bt = disturbance ? e.Bd : e.Bf;
  const MatrixXd& Dt = disturbance ? e.Dd : e.Df;
  const MatrixXd& Dmodel = disturbance ? model.Dd : model.Df;
  const Complex z = std::polar(1.0, omega * sample_time);
  Eigen::MatrixXcd zA = -e.A.cast<Complex>();
  zA.diagonal().array() += z;
  const Eigen::MatrixXcd R = Eigen::PartialPivLU<Eigen::MatrixXcd>(zA).inverse();  // small: n + m states
  const Eigen::MatrixXcd Y = R * Bt.cast<Complex>();   // N × q
  const Eigen::MatrixXcd W = e.C.cast<Complex>() * R;  // p × N
  const Eigen::MatrixXcd G = e.C.cast<Complex>() * Y + Dt.cast<Complex>();
  const Eigen::MatrixXcd GhW = G.adjoint() * W;  // q × N
  const MatrixXd dA = 2 * (Y * GhW).real().transpose();  // ∂φ/∂Ã
  const MatrixXd dB = 2 * GhW.real().transpose();        // ∂φ/∂B̃
  const MatrixXd& C = model.C;
  gradient.K4 = -dA.topLeftCorner(n, n) * C.transpose() - dB.topRows(n) * Dmodel.transpose();
  gradient.K3 = -dA.topRightCorner(n, m);
  gradient.K2 = dA.bottomLeftCorner(m, n) * C.transpose() + dB.bottomRows(m) * Dmodel.transpose();
  return G.squaredNorm();
}

/// ∇ log J by K2, K3, K4 at the extremal frequencies ω_d (of H∞,F) and ω_f (of H−,F) that
/// an index evaluation found; returns log J.
inline double log_J_gradient(const DynamicModel& model, const ErrorDynamics<double>& e, double omega_d,
                             double omega_f, double sample_time, GainGradient& gradient) {
  GainGradient gf;
  const double phi_d = frobenius_gradient(model, e, true, omega_d, sample_time, gradient);
  const double phi_f = frobenius_gradient(model, e, false, omega_f, sample_time, gf);
  gradient *= 0.5 / phi_d;
  gf *= -0.5 / phi_f;
  gradient += gf;
  return 0.5 * (std::log(phi_d) - std::log(phi_f));
}

}  // namespace sfd
