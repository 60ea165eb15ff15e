#pragma once
/// \file circle_poles.hpp
/// Poles on the unit circle (a motor's free angle: z = 1) make the plant's own
/// transfers infinite there, and their ratio ‖Gyd‖/‖Gyf‖ (J*, docs/method.md §4.4)
/// an ∞/∞ at that frequency (docs/method.md §4.7). Multiplying both channels by one scalar
/// φ(z) = (z − λ)/z (or (z − λ)(z − λ̄)/z² for a pair) changes no ratio of
/// their norms anywhere else, and makes the pole λ unobservable in the series
/// realisation, where it is removed exactly. What is left has no pole on the
/// circle: its response at λ is the limit of the original ratio there.
///
/// A mode that is already non-minimal (uncontrollable or unobservable) is
/// removed without a φ: it is in no transfer.

#include <complex>
#include <vector>

#include <Eigen/Householder>
#include <Eigen/QR>
#include <Eigen/SVD>

#include "detail/checks.hpp"
#include "error_dynamics.hpp"
#include "stability.hpp"
#include "state_space.hpp"

namespace sfd {

/// A system with its poles on the unit circle cancelled: at every ω off those
/// poles ‖system(e^{jωT})‖ = ‖G(e^{jωT})‖ · Π |e^{jωT} − λ| over `cancelled`.
struct CircleCancelled {
  StateSpace<double> system;
  std::vector<std::complex<double>> cancelled;  ///< the λ that a φ removed, pairs as two entries
};

/// A pole this near the unit circle is cancelled (|λ| within it of 1).
inline constexpr double circle_pole_tolerance = 1e-9;

namespace detail {

/// Removes an unobservable mode of (A, C) at λ (and λ̄) if there is one.
/// Returns false if (A − λI; C) has no null vector to 1e-10 of its scale.
inline bool remove_unobservable_mode(StateSpace<double>& g, std::complex<double> lambda) {
  const Eigen::Index n = g.A.rows(), p = g.C.rows();
  if (n == 0) return false;
  Eigen::MatrixXcd M(n + p, n);
  M.topRows(n) = g.A.cast<std::complex<double>>() - lambda * Eigen::MatrixXcd::Identity(n, n);
  M.bottomRows(p) = g.C.cast<std::complex<double>>();
  const double scale = std::max(1.0, std::max(g.A.norm(), g.C.norm()));
  const Eigen::JacobiSVD<Eigen::MatrixXcd> svd(M, Eigen::ComputeFullV);
  if (svd.singularValues()(n - 1) > 1e-10 * scale) return false;
  const Eigen::VectorXcd v = svd.matrixV().col(n - 1);
  const bool real = lambda.imag() == 0;
  MatrixXd V(n, real ? 1 : 2);
  if (real) {
    // the null vector of a real matrix, up to a complex unit factor
    const Eigen::Index k = [&] {
      Eigen::Index i;
      v.cwiseAbs().maxCoeff(&i);
      return i;
    }();
    V.col(0) = (v * (std::abs(v(k)) / v(k))).real();
  } else {
    V.col(0) = v.real();
    V.col(1) = v.imag();
  }
  const Eigen::Index k = V.cols();
  if (n < k) return false;
  const MatrixXd Q = V.householderQr().householderQ();
  const MatrixXd At = Q.transpose() * g.A * Q, Ct = g.C * Q;
  // V must be invariant and unobservable: else this was no such mode.
  if (At.bottomLeftCorner(n - k, k).norm() > 1e-8 * scale || Ct.leftCols(k).norm() > 1e-8 * scale) return false;
  g.A = At.bottomRightCorner(n - k, n - k).eval();
  g.B = (Q.transpose() * g.B).bottomRows(n - k).eval();
  g.C = Ct.rightCols(n - k).eval();
  return true;
}

/// A non-minimal mode at λ removed (unobservable, or uncontrollable via the dual).
inline bool remove_non_minimal_mode(StateSpace<double>& g, std::complex<double> lambda) {
  if (remove_unobservable_mode(g, lambda)) return true;
  StateSpace<double> dual = g.transposed();
  if (!remove_unobservable_mode(dual, std::conj(lambda))) return false;
  g = dual.transposed();
  return true;
}

/// φ(z)·G(z): G followed by 1 − λ z⁻¹ (real λ) or 1 − 2Re λ z⁻¹ + |λ|² z⁻² (a pair).
inline StateSpace<double> times_phi(const StateSpace<double>& g, std::complex<double> lambda) {
  const Eigen::Index n = g.A.rows(), p = g.C.rows(), m = g.B.cols();
  const bool real = lambda.imag() == 0;
  const Eigen::Index N = n + (real ? p : 2 * p);
  StateSpace<double> s{MatrixXd::Zero(N, N), MatrixXd::Zero(N, m), MatrixXd::Zero(p, N), g.D, g.dt};
  s.A.topLeftCorner(n, n) = g.A;
  s.A.block(n, 0, p, n) = g.C;  // s1(k+1) = y(k)
  s.B.topRows(n) = g.B;
  s.B.middleRows(n, p) = g.D;
  s.C.leftCols(n) = g.C;
  if (real) {
    s.C.middleCols(n, p) = -lambda.real() * MatrixXd::Identity(p, p);
  } else {
    s.A.block(n + p, n, p, p) = MatrixXd::Identity(p, p);  // s2(k+1) = s1(k)
    s.C.middleCols(n, p) = -2 * lambda.real() * MatrixXd::Identity(p, p);
    s.C.middleCols(n + p, p) = std::norm(lambda) * MatrixXd::Identity(p, p);
  }
  return s;
}

}  // namespace detail

/// G with every pole on the unit circle (to circle_pole_tolerance) cancelled as
/// the file's comment says. A pole that neither a φ nor a non-minimal removal
/// takes away (one a hair off the circle) is left where it is: there G is finite.
inline CircleCancelled cancel_circle_poles(const StateSpace<double>& g) {
  g.validate();
  CircleCancelled out{g, {}};
  StateSpace<double>& s = out.system;
  std::vector<std::complex<double>> kept;
  const auto is_kept = [&](std::complex<double> l) {
    for (auto k : kept)
      if (std::abs(k - l) <= 1e-6) return true;
    return false;
  };
  for (Eigen::Index round = 0; round < 4 * (g.A.rows() + 1) && s.A.rows() > 0; ++round) {
    const Eigen::VectorXcd lambda = eigenvalues(s.A);
    std::complex<double> l;
    bool found = false;
    for (Eigen::Index i = 0; i < lambda.size() && !found; ++i) {
      l = lambda(i);
      found = std::abs(std::abs(l) - 1) <= circle_pole_tolerance && l.imag() >= 0 && !is_kept(l);
    }
    if (!found) break;
    // Real poles (z = ±1) exactly: a repeated one is computed split by about √ε.
    if (std::abs(l.imag()) <= 1e-6) l = {l.real() > 0 ? 1.0 : -1.0, 0.0};
    else l /= std::abs(l);
    if (detail::remove_non_minimal_mode(s, l)) continue;
    StateSpace<double> t = detail::times_phi(s, l);
    if (detail::remove_unobservable_mode(t, l)) {
      s = std::move(t);
      out.cancelled.push_back(l);
      if (l.imag() != 0) out.cancelled.push_back(std::conj(l));
    } else {
      kept.push_back(l);
    }
  }
  return out;
}

/// The plant's own channels Gyd and Gyf (docs/method.md §4.4) with their common
/// poles on the circle cancelled by one φ: their ratio of norms is unchanged off
/// those poles and finite (the limit) at them.
struct PlantChannels {
  StateSpace<double> yd, yf;
  std::vector<std::complex<double>> cancelled;
};

template <typename Dims>
PlantChannels plant_channels(const NominalModel<double, Dims>& model, double sample_time) {
  const Eigen::Index nd = model.Bd.cols(), nf = model.Bf.cols();
  MatrixXd B(model.Al.rows(), nd + nf), D(model.C.rows(), nd + nf);
  B << model.Bd, model.Bf;
  D << model.Dd, model.Df;
  CircleCancelled c = cancel_circle_poles({model.Al, B, model.C, D, sample_time});
  const StateSpace<double>& s = c.system;
  return {{s.A, s.B.leftCols(nd), s.C, s.D.leftCols(nd), sample_time},
          {s.A, s.B.rightCols(nf), s.C, s.D.rightCols(nf), sample_time},
          std::move(c.cancelled)};
}

}  // namespace sfd
