#pragma once
/// \file hamiltonian_hinf.hpp
/// A test oracle: the H∞ norm sup_ω σ_max(G(e^{jωT})) by the level-set
/// iteration of Bruinsma & Steinbuch (1990) on the continuous-time Hamiltonian
/// after the bilinear map z = (1 + s)/(1 − s) — another route than the
/// library's discrete-time pencil (level_set.hpp). For min(p, inputs) = 1 it
/// equals H∞,F over [0, π/T].

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>

#include "sfd/band_extremum.hpp"
#include "sfd/frequency_response.hpp"
#include "sfd/indices.hpp"
#include "sfd/stability.hpp"

namespace sfd::test {

struct LevelSetResult {
  double value = 0;  ///< the H∞ norm (a lower bound within rel_tol of the supremum)
  double omega = 0;  ///< where it is attained [rad/s]
  int iterations = 0;
  ExtremumStatus status = ExtremumStatus::Converged;
};

namespace detail {
inline double sigma_max(const StateSpace<double>& sys, double omega) {
  const Eigen::MatrixXcd G = frequency_response_dense(sys, omega);
  if (G.size() == 0) return 0;
  return Eigen::JacobiSVD<Eigen::MatrixXcd>(G).singularValues()(0);
}
}  // namespace detail

/// H∞ norm of a stable discrete-time system to relative accuracy `rel_tol`.
/// ρ(A) ≥ 1 − circle_tolerance gives +∞ with status Unstable. Throws sfd::Error for a bad system.
inline LevelSetResult hinf_norm_hamiltonian(const StateSpace<double>& sys, double rel_tol = 1e-10) {
  sys.validate();
  LevelSetResult res;
  if (!strictly_stable(spectral_radius(sys.A))) {
    res.value = std::numeric_limits<double>::infinity();
    res.status = ExtremumStatus::Unstable;
    return res;
  }
  const double T = sys.dt;
  const Eigen::Index n = sys.A.rows(), nw = sys.B.cols(), ne = sys.C.rows();

  // Lower bound from a coarse grid and the pole angles.
  std::vector<double> start;
  for (int i = 0; i <= 64; ++i) start.push_back(pi / T * i / 64.0);
  for (const auto& c : sfd::Poles(sys.A).frequencies(T)) start.push_back(c.omega);
  for (double w : start) {
    const double s = detail::sigma_max(sys, w);
    if (s > res.value) res.value = s, res.omega = w;
  }
  if (n == 0 || res.value == 0) return res;

  // The bilinear map sends ω = π/T to s = ∞, where the Hamiltonian below is
  // ill-conditioned (γ near σ_max(D_c)). For a peak in the upper half, work on
  // G(−z), the system (−A, −B, C, D), whose ω' = π/T − ω.
  const bool flip = res.omega > 0.5 * pi / T;
  const MatrixXd A = flip ? MatrixXd(-sys.A) : sys.A;
  const MatrixXd B = flip ? MatrixXd(-sys.B) : sys.B;
  auto original_omega = [&](double w) { return flip ? pi / T - w : w; };

  // Continuous-time equivalent: G_c(s) = G(z), z = (1 + s)/(1 − s), θ = 2 atan(ω_c).
  const MatrixXd I = MatrixXd::Identity(n, n);
  const Eigen::PartialPivLU<MatrixXd> lu(A + I);
  const MatrixXd Ac = lu.solve(A - I);
  const MatrixXd Bc = std::sqrt(2.0) * lu.solve(B);
  const MatrixXd Cc = std::sqrt(2.0) * sys.C * lu.inverse();
  const MatrixXd Dc = sys.D - sys.C * lu.solve(B);

  for (res.iterations = 1; res.iterations <= 100; ++res.iterations) {
    const double g = (1 + 2 * rel_tol) * res.value;
    const MatrixXd R = Dc.transpose() * Dc - g * g * MatrixXd::Identity(nw, nw);
    const MatrixXd S = Dc * Dc.transpose() - g * g * MatrixXd::Identity(ne, ne);
    const Eigen::PartialPivLU<MatrixXd> Rlu(R), Slu(S);
    MatrixXd H(2 * n, 2 * n);
    H.topLeftCorner(n, n) = Ac - Bc * Rlu.solve(Dc.transpose() * Cc);
    H.topRightCorner(n, n) = -g * Bc * Rlu.solve(Bc.transpose());
    H.bottomLeftCorner(n, n) = g * Cc.transpose() * Slu.solve(Cc);
    H.bottomRightCorner(n, n) = -Ac.transpose() + Cc.transpose() * Dc * Rlu.solve(Bc.transpose());
    Eigen::EigenSolver<MatrixXd> es(H, false);
    std::vector<double> crossings;
    for (Eigen::Index i = 0; i < es.eigenvalues().size(); ++i) {
      const auto l = es.eigenvalues()(i);
      if (std::abs(l.real()) <= 1e-7 * (1 + std::abs(l)) && l.imag() >= 0) crossings.push_back(l.imag());
    }
    if (crossings.empty()) break;  // no frequency reaches g: res.value is within rel_tol
    std::sort(crossings.begin(), crossings.end());
    // Intervals above the level lie between consecutive crossings, or around 0.
    std::vector<double> probes{0.0};
    if (crossings.size() == 1) probes.push_back(crossings[0]);
    for (std::size_t i = 0; i + 1 < crossings.size(); ++i) probes.push_back(0.5 * (crossings[i] + crossings[i + 1]));
    double best = 0, best_w = 0;
    for (double wc : probes) {
      const double w = original_omega(2 * std::atan(wc) / T);
      const double s = detail::sigma_max(sys, w);
      if (s > best) best = s, best_w = w;
    }
    if (best <= res.value) break;  // crossings were rounding artefacts: nothing above the level
    res.value = best;
    res.omega = best_w;
  }
  return res;
}

}  // namespace sfd::test
