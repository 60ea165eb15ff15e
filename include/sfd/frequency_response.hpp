#pragma once
/// \file frequency_response.hpp
/// G(e^{jωT}) = C (zI − A)⁻¹ B + D, evaluated fast: A is reduced to Hessenberg
/// form once, then each frequency costs O(n²) per right-hand side instead of
/// an O(n³) dense solve. The system is balanced first (balance.hpp). The
/// dense path is kept as the reference.

#include <cmath>
#include <algorithm>
#include <complex>
#include <limits>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "balance.hpp"
#include "band.hpp"
#include "state_space.hpp"

namespace sfd {

/// ‖G(e^{jωT})‖_F for many ω after one O(n³) set-up. Works on the dual system
/// when that has fewer right-hand sides (the Frobenius norm is transpose-invariant).
class FrequencyResponse {
 public:
  using Complex = std::complex<double>;
  using CMat = Eigen::MatrixXcd;

  /// Throws sfd::Error for inconsistent sizes, non-finite entries or dt ≤ 0.
  explicit FrequencyResponse(const StateSpace<double>& sys) : T_(sys.dt) {
    sys.validate();
    transposed_ = sys.C.rows() < sys.B.cols();
    const StateSpace<double> given = transposed_ ? sys.transposed() : sys;
    // Balancing by powers of two changes no response, only the rounding of the
    // reduction below (entries from 1e-8 to 1e8 would otherwise cost digits).
    const Balanced<double> bal = balance<double>(given.A, given.B, given.C);
    const StateSpace<double> s{bal.A, bal.B, bal.C, given.D, given.dt};
    const Eigen::Index n = s.A.rows();
    MatrixXd Q = MatrixXd::Identity(n, n);
    MatrixXd H = s.A;
    if (n > 2) {  // n ≤ 2 is Hessenberg already
      Eigen::HessenbergDecomposition<MatrixXd> hd(s.A);
      H = hd.matrixH();
      Q = hd.matrixQ();
    }
    n_ = n;
    nrhs_ = s.B.cols();
    nout_ = s.C.rows();
    const MatrixXd Bh = Q.transpose() * s.B, Ch = s.C * Q;
    H_.resize(std::size_t(n * n));
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < n; ++j) H_[std::size_t(i * n + j)] = H(i, j);
    Bh_.resize(std::size_t(n * nrhs_));
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index c = 0; c < nrhs_; ++c) Bh_[std::size_t(i * nrhs_ + c)] = Bh(i, c);
    Ch_.resize(std::size_t(nout_ * n));
    for (Eigen::Index r = 0; r < nout_; ++r)
      for (Eigen::Index i = 0; i < n; ++i) Ch_[std::size_t(r * n + i)] = Ch(r, i);
    D_ = s.D;
    M_.assign(std::size_t(n * n), Complex(0));
    X_.assign(std::size_t(n * nrhs_), Complex(0));
    G_.assign(std::size_t(nout_ * nrhs_), Complex(0));
  }

  /// ‖G(e^{jωT})‖_F, +∞ where zI − A is singular. ω in rad/s. Does not allocate.
  double frobenius_norm(double omega) {
    if (!evaluate(omega)) return std::numeric_limits<double>::infinity();
    double s = 0;
    for (const Complex& g : G_) s += std::norm(g);
    return std::sqrt(s);
  }

  /// G(e^{jωT}) itself (of the original system, not its dual); +∞ entries where singular.
  CMat response(double omega) {
    CMat G(D_.rows(), D_.cols());
    if (!evaluate(omega)) {
      G.setConstant(Complex(std::numeric_limits<double>::infinity()));
    } else {
      for (Eigen::Index r = 0; r < G.rows(); ++r)
        for (Eigen::Index c = 0; c < G.cols(); ++c) G(r, c) = G_[std::size_t(r * G.cols() + c)];
    }
    return transposed_ ? CMat(G.transpose()) : G;
  }

  double sample_time() const { return T_; }
  Eigen::Index states() const { return n_; }

 private:
  // Plain complex arithmetic: std::complex's operator* checks for NaN/∞
  // (Annex G) and costs a library call per product in this inner loop.
  static Complex mul(Complex a, Complex b) {
    return {a.real() * b.real() - a.imag() * b.imag(), a.real() * b.imag() + a.imag() * b.real()};
  }
  static Complex div(Complex a, Complex b) {
    const double d = b.real() * b.real() + b.imag() * b.imag();
    return {(a.real() * b.real() + a.imag() * b.imag()) / d, (a.imag() * b.real() - a.real() * b.imag()) / d};
  }

  /// Gaussian elimination on the Hessenberg matrix zI − H with partial pivoting
  /// between neighbouring rows, then back substitution: O(n²) per right-hand
  /// side. Row-major scratch, raw loops: the sizes are small and Eigen's
  /// expression overhead would dominate. Returns false if zI − H is singular.
  bool evaluate(double omega) {
    const Complex z = std::polar(1.0, omega * T_);
    const Eigen::Index n = n_, nr = nrhs_, no = nout_;
    Complex* M = M_.data();
    Complex* X = X_.data();
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = std::max<Eigen::Index>(0, i - 1); j < n; ++j)
        M[i * n + j] = Complex(-H_[std::size_t(i * n + j)] + (i == j ? z.real() : 0.0), i == j ? z.imag() : 0.0);
    std::copy(Bh_.begin(), Bh_.end(), X_.begin());
    for (Eigen::Index k = 0; k + 1 < n; ++k) {
      Complex* rk = M + k * n;
      Complex* rk1 = M + (k + 1) * n;
      if (std::norm(rk1[k]) > std::norm(rk[k])) {
        for (Eigen::Index j = k; j < n; ++j) std::swap(rk[j], rk1[j]);
        for (Eigen::Index c = 0; c < nr; ++c) std::swap(X[k * nr + c], X[(k + 1) * nr + c]);
      }
      if (rk[k] == Complex(0)) return false;
      const Complex l = div(rk1[k], rk[k]);
      for (Eigen::Index j = k + 1; j < n; ++j) rk1[j] -= mul(l, rk[j]);
      for (Eigen::Index c = 0; c < nr; ++c) X[(k + 1) * nr + c] -= mul(l, X[k * nr + c]);
    }
    for (Eigen::Index i = n - 1; i >= 0; --i) {
      const Complex* ri = M + i * n;
      if (ri[i] == Complex(0)) return false;
      for (Eigen::Index c = 0; c < nr; ++c) {
        Complex s = X[i * nr + c];
        for (Eigen::Index j = i + 1; j < n; ++j) s -= mul(ri[j], X[j * nr + c]);
        X[i * nr + c] = div(s, ri[i]);
      }
    }
    for (Eigen::Index r = 0; r < no; ++r) {
      const double* ch = Ch_.data() + r * n;  // real: half the work of a complex product
      for (Eigen::Index c = 0; c < nr; ++c) {
        double re = D_(r, c), im = 0;
        for (Eigen::Index i = 0; i < n; ++i) {
          re += ch[i] * X[i * nr + c].real();
          im += ch[i] * X[i * nr + c].imag();
        }
        G_[std::size_t(r * nr + c)] = Complex(re, im);
      }
    }
    return true;
  }

  double T_;
  bool transposed_ = false;
  Eigen::Index n_ = 0, nrhs_ = 0, nout_ = 0;
  std::vector<double> H_;    // row-major Hessenberg form of A
  std::vector<Complex> Bh_;  // row-major Qᵀ B (complex: it seeds the complex solve)
  std::vector<double> Ch_;   // row-major C Q
  MatrixXd D_;
  std::vector<Complex> M_, X_, G_;
};

/// Reference: G(e^{jωT}) by a dense LU of zI − A at this frequency, O(n³).
inline Eigen::MatrixXcd frequency_response_dense(const StateSpace<double>& sys, double omega) {
  using Complex = std::complex<double>;
  const Complex z = std::polar(1.0, omega * sys.dt);
  const Eigen::Index n = sys.A.rows();
  const Eigen::MatrixXcd M = z * Eigen::MatrixXcd::Identity(n, n) - sys.A.cast<Complex>();
  return sys.C.cast<Complex>() * M.partialPivLu().solve(sys.B.cast<Complex>()) + sys.D.cast<Complex>();
}

}  // namespace sfd
