#pragma once
/// \file frequency_response.hpp
/// G(e^{jωT}) = C (zI − A)⁻¹ B + D, evaluated fast: A is reduced to Hessenberg
/// form once, then each frequency costs O(n²) per right-hand side instead of
/// an O(n³) dense solve. The dense path is kept as the reference.

#include <cmath>
#include <complex>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "state_space.hpp"

namespace sfd {

/// ‖G(e^{jωT})‖_F for many ω after one O(n³) set-up. Works on the dual system
/// when that has fewer right-hand sides (the Frobenius norm is transpose-invariant).
class FrequencyResponse {
 public:
  using Complex = std::complex<double>;
  using CMat = Eigen::MatrixXcd;

  /// Throws sfd::Error for inconsistent sizes, non-finite entries or T ≤ 0.
  FrequencyResponse(const StateSpace<double>& sys, double sample_time) : T_(sample_time) {
    sys.validate();
    if (!(T_ > 0) || !std::isfinite(T_)) detail::raise("sample_time", "must be finite and > 0, got ", T_);
    transposed_ = sys.C.rows() < sys.B.cols();
    const StateSpace<double> s = transposed_ ? sys.transposed() : sys;
    const Eigen::Index n = s.A.rows();
    MatrixXd Q = MatrixXd::Identity(n, n);
    H_ = s.A;
    if (n > 2) {  // (Eigen's Hessenberg reduction needs n ≥ 1; n ≤ 2 is Hessenberg already)
      Eigen::HessenbergDecomposition<MatrixXd> hd(s.A);
      H_ = hd.matrixH();
      Q = hd.matrixQ();
    }
    Bh_ = (Q.transpose() * s.B).cast<Complex>();
    Ch_ = (s.C * Q).cast<Complex>();
    D_ = s.D.cast<Complex>();
    M_.resize(n, n);
    X_.resize(n, Bh_.cols());
    G_.resize(D_.rows(), D_.cols());
  }

  /// ‖G(e^{jωT})‖_F, +∞ where zI − A is singular. ω in rad/s. Does not allocate.
  double frobenius_norm(double omega) {
    evaluate(omega);
    return G_.norm();
  }

  /// G(e^{jωT}) itself (of the original system, not its dual).
  CMat response(double omega) {
    evaluate(omega);
    return transposed_ ? CMat(G_.transpose()) : G_;
  }

  double sample_time() const { return T_; }
  Eigen::Index states() const { return H_.rows(); }

 private:
  /// Gaussian elimination on the Hessenberg matrix zI − H with partial pivoting
  /// between neighbouring rows, then back substitution: O(n²) per column.
  void evaluate(double omega) {
    const Complex z = std::polar(1.0, omega * T_);
    const Eigen::Index n = H_.rows();
    M_ = -H_.cast<Complex>();
    M_.diagonal().array() += z;
    X_ = Bh_;
    bool singular = false;
    for (Eigen::Index k = 0; k + 1 < n; ++k) {
      if (std::abs(M_(k + 1, k)) > std::abs(M_(k, k))) {
        M_.row(k).tail(n - k).swap(M_.row(k + 1).tail(n - k));
        X_.row(k).swap(X_.row(k + 1));
      }
      if (M_(k, k) == Complex(0)) {
        singular = true;
        break;
      }
      const Complex l = M_(k + 1, k) / M_(k, k);
      if (l != Complex(0)) {
        M_.row(k + 1).tail(n - k - 1) -= l * M_.row(k).tail(n - k - 1);
        X_.row(k + 1) -= l * X_.row(k);
      }
    }
    if (n > 0 && M_(n - 1, n - 1) == Complex(0)) singular = true;
    if (singular) {
      G_.setConstant(Complex(std::numeric_limits<double>::infinity()));
      return;
    }
    for (Eigen::Index i = n - 1; i >= 0; --i) {
      if (i + 1 < n) X_.row(i).noalias() -= M_.row(i).tail(n - i - 1) * X_.bottomRows(n - i - 1);
      X_.row(i) /= M_(i, i);
    }
    G_ = D_;
    G_.noalias() += Ch_ * X_;
  }

  double T_;
  bool transposed_ = false;
  MatrixXd H_;
  CMat Bh_, Ch_, D_, M_, X_, G_;
};

/// Reference: G(e^{jωT}) by a dense LU of zI − A at this frequency, O(n³).
inline Eigen::MatrixXcd frequency_response_dense(const StateSpace<double>& sys, double omega, double sample_time) {
  using Complex = std::complex<double>;
  const Complex z = std::polar(1.0, omega * sample_time);
  const Eigen::Index n = sys.A.rows();
  const Eigen::MatrixXcd M = z * Eigen::MatrixXcd::Identity(n, n) - sys.A.cast<Complex>();
  return sys.C.cast<Complex>() * M.partialPivLu().solve(sys.B.cast<Complex>()) + sys.D.cast<Complex>();
}

}  // namespace sfd
