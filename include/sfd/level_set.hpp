#pragma once
/// \file level_set.hpp
/// Certificates for the band extrema of indices.hpp. A sweep of a frequency grid
/// can step over a narrow peak; a level set cannot. For a level γ, the
/// frequencies where ‖G(e^{jωT})‖_F = γ (or ‖Gd‖_F = γ‖Gf‖_F) are the
/// generalised eigenvalues on the unit circle of a symplectic pencil, all of
/// them, whatever their spacing. Between two neighbouring crossings the sign of
/// f − γ is constant, so one evaluation per interval tells whether any
/// frequency of the band exceeds γ (the level-set idea of Boyd, Balakrishnan &
/// Kabamba and of Bruinsma & Steinbuch, here in discrete time and on a band).
///
/// Several outputs and inputs reduce to one input: the columns of G stacked
/// into one column have the same Frobenius norm, so the scalar function
/// ‖G‖_F² − γ² is y^H y − γ² for a one-input system y.

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "balance.hpp"
#include "band.hpp"
#include "band_extremum.hpp"
#include "state_space.hpp"

namespace sfd {

/// A one-input system whose output stacks the columns of G: block j is G e_j,
/// so its response has the Frobenius norm of G's. States: n × inputs of G.
inline StateSpace<double> stacked_columns(const StateSpace<double>& g) {
  const Eigen::Index n = g.A.rows(), p = g.C.rows(), m = g.B.cols();
  StateSpace<double> s{MatrixXd::Zero(n * m, n * m), MatrixXd(n * m, 1), MatrixXd::Zero(p * m, n * m),
                       MatrixXd(p * m, 1), g.dt};
  for (Eigen::Index j = 0; j < m; ++j) {
    s.A.block(j * n, j * n, n, n) = g.A;
    s.B.block(j * n, 0, n, 1) = g.B.col(j);
    s.C.block(j * p, j * n, p, n) = g.C;
    s.D.block(j * p, 0, p, 1) = g.D.col(j);
  }
  return s;
}

/// The level sets of a scalar function of frequency f ≥ 0, one of
///  - f = ‖G‖_F                (frobenius), or
///  - f = ‖N‖_F / ‖M‖_F        (ratio; N and M share A: the plant's own channels).
/// Both are written as φ(ω) = y^H W y with y the response of one one-input
/// system, whose outputs are weighted per row (numerator rows +, denominator −).
class LevelSets {
 public:
  static LevelSets frobenius(const StateSpace<double>& g) {
    // Stack the shorter side: G or its dual (Gᵀ has the same norm at every ω).
    const StateSpace<double> s = stacked_columns(g.B.cols() <= g.C.rows() ? g : g.transposed());
    return LevelSets(s, std::vector<bool>(std::size_t(s.C.rows()), true));
  }

  static LevelSets ratio(const StateSpace<double>& num, const StateSpace<double>& den) {
    // Rows of [N M] stacked: ‖N‖² − γ²‖M‖² sums over the rows of both.
    const Eigen::Index nn = num.B.cols(), nm = den.B.cols();
    MatrixXd B(num.B.rows(), nn + nm), D(num.D.rows(), nn + nm);
    B << num.B, den.B;
    D << num.D, den.D;
    const StateSpace<double> s = stacked_columns(StateSpace<double>{num.A, B, num.C, D, num.dt}.transposed());
    std::vector<bool> numerator;
    for (Eigen::Index k = 0; k < num.C.rows(); ++k)
      for (Eigen::Index j = 0; j < nn + nm; ++j) numerator.push_back(j < nn);
    return LevelSets(s, numerator);
  }

  /// G ≡ 0 (every Markov parameter D, C B, C A B, … is exactly zero).
  bool identically_zero() const { return zero_; }

  /// The frequencies in [0, π/T] where f may equal `level` > 0: the pencil's
  /// eigenvalues within 1e-6 of the unit circle (a superset: near-misses are
  /// sorted out by evaluating f). `ok` is false if the QZ iteration failed.
  std::vector<double> crossings(double level, double sample_time, bool& ok) const {
    ok = true;
    const Eigen::Index n = A_.rows();
    if (n == 0) return {};  // f is constant
    // φ/γ = y^H W y with W = 1/γ on numerator rows and −γ on denominator rows,
    // minus γ for the Frobenius case (no denominator): balanced around f = γ.
    VectorXd w(C_.rows());
    for (Eigen::Index i = 0; i < w.size(); ++i) w(i) = numerator_[std::size_t(i)] ? 1 / level : -level;
    const double r = has_denominator_ ? 0.0 : level;
    const MatrixXd CtW = C_.transpose() * w.asDiagonal();
    const Eigen::Index N = 2 * n + 1;
    MatrixXd M = MatrixXd::Zero(N, N), E = MatrixXd::Zero(N, N);
    M.block(0, 0, n, n) = A_;
    M.block(0, 2 * n, n, 1) = B_;
    M.block(n, 0, n, n) = CtW * C_;
    M.block(n, n, n, n) = -MatrixXd::Identity(n, n);
    M.block(n, 2 * n, n, 1) = CtW * D_;
    M.block(2 * n, 0, 1, n) = (CtW * D_).transpose();
    M(2 * n, 2 * n) = (D_.transpose() * w.asDiagonal() * D_)(0, 0) - r;
    E.block(0, 0, n, n) = MatrixXd::Identity(n, n);
    E.block(n, n, n, n) = -A_.transpose();
    E.block(2 * n, n, 1, n) = -B_.transpose();
    // The pencil's eigenvalues by a standard eigenproblem (several times faster
    // than QZ here): z = σ(1 + s)/(1 − s) maps it to (M − σE) − s(M + σE), and
    // M + σE is regular unless z = −σ is a crossing. σ puts that point at the
    // end of [0, π/T] (z = 1 or −1) where f is farther from the level.
    const double sigma = nearer_at_zero(level) ? 1.0 : -1.0;
    const Eigen::PartialPivLU<MatrixXd> lu(M + sigma * E);
    const MatrixXd X = lu.solve(M - sigma * E);
    if (!X.allFinite()) {
      ok = false;
      return {};
    }
    Eigen::EigenSolver<MatrixXd> es(balance<double>(X).A, /*computeEigenvectors=*/false);
    if (es.info() != Eigen::Success) {
      ok = false;
      return {};
    }
    std::vector<double> out;
    for (Eigen::Index i = 0; i < N; ++i) {
      const std::complex<double> s = es.eigenvalues()(i);
      if (std::abs(1.0 - s) == 0) continue;  // z = ∞
      const std::complex<double> z = sigma * (1.0 + s) / (1.0 - s);
      if (std::abs(std::abs(z) - 1) <= 1e-6) out.push_back(std::abs(std::arg(z)) / sample_time);
    }
    std::sort(out.begin(), out.end());
    return out;
  }

 private:
  /// Whether f is relatively nearer `level` at ω = 0 (z = 1) than at ω = π/T (z = −1).
  bool nearer_at_zero(double level) const {
    auto distance = [&](const VectorXd& y) {
      if (!y.allFinite()) return std::numeric_limits<double>::infinity();  // a pole there
      double phi = has_denominator_ ? 0.0 : -level, scale = has_denominator_ ? 0.0 : level;
      for (Eigen::Index i = 0; i < y.size(); ++i) {
        const double w = numerator_[std::size_t(i)] ? 1 / level : -level;
        phi += w * y(i) * y(i);
        scale += std::abs(w) * y(i) * y(i);
      }
      return scale > 0 ? std::abs(phi) / scale : 0.0;
    };
    return distance(at_zero_) < distance(at_nyquist_);
  }

  /// The response at z = ±1 (real), +∞ entries where zI − A is singular.
  VectorXd real_response(double z) const {
    const Eigen::Index n = A_.rows();
    const Eigen::FullPivLU<MatrixXd> lu(z * MatrixXd::Identity(n, n) - A_);
    if (!lu.isInvertible()) return VectorXd::Constant(C_.rows(), std::numeric_limits<double>::infinity());
    return C_ * lu.solve(B_) + D_;
  }

  LevelSets(const StateSpace<double>& s, std::vector<bool> numerator) : numerator_(std::move(numerator)) {
    const Balanced<double> b = balance<double>(s.A, s.B, s.C);  // exact rescaling: better rounding in QZ
    A_ = b.A;
    B_ = b.B;
    C_ = b.C;
    D_ = s.D;
    has_denominator_ = std::find(numerator_.begin(), numerator_.end(), false) != numerator_.end();
    at_zero_ = real_response(1);
    at_nyquist_ = real_response(-1);
    zero_ = D_.isZero(0);
    MatrixXd AkB = B_;
    for (Eigen::Index k = 0; zero_ && k < A_.rows(); ++k, AkB = A_ * AkB) zero_ = (C_ * AkB).isZero(0);
  }

  MatrixXd A_, B_, C_, D_;
  VectorXd at_zero_, at_nyquist_;
  std::vector<bool> numerator_;
  bool has_denominator_ = false;
  bool zero_ = false;
};

/// Certifies a band extremum of f found by a sweep, refining it if the sweep
/// missed: afterwards no frequency of the band has f above (sign = +1) or below
/// (sign = −1) `e.value` by more than rel_tol relative, and e.certified says so.
/// f must be the function whose level sets `sets` describes. Non-finite values
/// of f (a pole on the circle) are not compared.
template <typename F>
void certify_extremum(BandExtremum& e, F&& f, const LevelSets& sets, const FrequencyBand& band, int sign,
                      double sample_time, double rel_tol = 1e-10) {
  e.certified = false;
  for (int round = 0; round < 60; ++round) {
    if (e.value == 0 && (sign < 0 || sets.identically_zero())) {  // nothing is below 0, or above it
      e.certified = true;
      return;
    }
    if (!(e.value > 0 && std::isfinite(e.value))) return;
    const double level = e.value * (1 + sign * rel_tol);
    bool ok = true;
    const std::vector<double> cross = sets.crossings(level, sample_time, ok);
    if (!ok) return;
    std::vector<double> at{band.low};
    for (double c : cross)
      if (c > band.low && c < band.high) at.push_back(c);
    at.push_back(band.high);
    // One probe per interval between crossings (and the band's ends): f − level
    // keeps its sign inside each, so the probe decides the whole interval.
    const std::size_t last = at.size() - 1;
    double best = sign * e.value, best_at = e.omega, lo = 0, hi = 0;
    bool beyond = false;
    for (std::size_t i = 0; i <= last; ++i) {
      for (int k = 0; k < 2; ++k) {
        if (k == 1 && i == last) break;
        const double w = k == 0 ? at[i] : 0.5 * (at[i] + at[i + 1]);
        const double v = f(w);
        ++e.evaluations;
        if (!std::isfinite(v) || !(sign * v > sign * level && sign * v > best)) continue;
        best = sign * v, best_at = w, beyond = true;
        lo = k == 0 ? at[i == 0 ? 0 : i - 1] : at[i];  // an end point: both intervals beside it
        hi = at[std::min(i + 1, last)];
      }
    }
    if (!beyond) {
      e.certified = true;
      return;
    }
    // Beyond the level somewhere: climb to the local extremum there, then test again.
    const auto r = detail::brent_maximise([&](double w) { return sign * f(w); }, lo, hi, best_at, best,
                                          1e-12 * std::max(1.0, std::abs(best_at)));
    e.evaluations += r.evaluations;
    e.value = sign * r.value;
    e.omega = r.x;
    e.omega_accuracy = r.bracket;
    e.value_accuracy = r.value_spread;
  }
}

}  // namespace sfd
