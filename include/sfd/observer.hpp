#pragma once
/// \file observer.hpp
/// The dynamic robust observer of SPEC §2 (paper eqs 14–15); m = 0 is the
/// conventional observer.

#include "detail/checks.hpp"
#include "plant.hpp"
#include "types.hpp"

namespace sfd {

/// Gains of the dynamic observer. Sizes: K1 m×m, K2 m×p, K3 n×m, K4 n×p.
template <typename Scalar_, int N, int P, int M>
struct ObserverGains {
  using Scalar = Scalar_;
  Matrix<Scalar, M, M> K1;
  Matrix<Scalar, M, P> K2;
  Matrix<Scalar, N, M> K3;
  Matrix<Scalar, N, P> K4;

  Eigen::Index m() const { return K1.rows(); }

  /// Throws sfd::Error unless the sizes fit n states, p outputs and all entries are finite.
  void validate(Eigen::Index n, Eigen::Index p) const {
    const Eigen::Index m_ = K1.rows();
    detail::check_matrix("K1", K1, m_, m_);
    detail::check_matrix("K2", K2, m_, p);
    detail::check_matrix("K3", K3, n, m_);
    detail::check_matrix("K4", K4, n, p);
  }

  /// The conventional observer x̂(k+1) = Al x̂ + B u + L r: m = 0, K4 = L.
  template <typename DerivedL>
  static ObserverGains conventional(const Eigen::MatrixBase<DerivedL>& L) {
    static_assert(M == 0 || M == Dynamic, "the conventional observer has m = 0");
    ObserverGains g;
    g.K1.resize(0, 0);
    g.K2.resize(0, L.cols());
    g.K3.resize(L.rows(), 0);
    g.K4 = L;
    return g;
  }
};

/// r(k) = y(k) − C x̂(k);  z(k+1) = K1 z + K2 r;  x̂(k+1) = Al x̂ + B u + K3 z + K4 r.
/// Starts from x̂(0) = 0, z(0) = 0. For fixed sizes step() does not allocate;
/// for Dynamic sizes it does not allocate either once constructed.
template <typename Scalar_, int N, int NU, int P, int M>
class Observer {
 public:
  using Scalar = Scalar_;
  using Gains = ObserverGains<Scalar, N, P, M>;
  using State = Vector<Scalar, N>;
  using Input = Vector<Scalar, NU>;
  using Output = Vector<Scalar, P>;
  using Internal = Vector<Scalar, M>;

  /// Throws sfd::Error on inconsistent sizes or non-finite entries.
  template <typename DA, typename DB, typename DC>
  Observer(const Eigen::MatrixBase<DA>& Al, const Eigen::MatrixBase<DB>& B, const Eigen::MatrixBase<DC>& C,
           const Gains& gains)
      : Al_(Al), B_(B), C_(C), g_(gains) {
    const Eigen::Index n = Al_.rows();
    if (n < 1) detail::raise("Al", "the observer needs at least one state");
    detail::check_matrix("Al", Al_, n, n);
    detail::check_matrix("B", B_, n, B_.cols());
    detail::check_matrix("C", C_, C_.rows(), n);
    g_.validate(n, C_.rows());
    reset();
  }

  /// Observer on the base-zone model of a plant (SPEC §1.4).
  template <typename Dims>
  Observer(const NominalModel<Scalar, Dims>& model, const Gains& gains) : Observer(model.Al, model.B, model.C, gains) {}

  /// Back to x̂ = 0, z = 0.
  void reset() {
    xhat_.setZero(Al_.rows());
    xhat_next_.setZero(Al_.rows());
    z_.setZero(g_.m());
    z_next_.setZero(g_.m());
    r_.setZero(C_.rows());
  }

  /// One sample: returns r(k) and advances to k+1. Sizes are not checked (hot path).
  const Output& step(const Input& u, const Output& y) {
    r_ = y;
    r_.noalias() -= C_ * xhat_;
    z_next_.noalias() = g_.K1 * z_;
    z_next_.noalias() += g_.K2 * r_;
    xhat_next_.noalias() = Al_ * xhat_;
    xhat_next_.noalias() += B_ * u;
    xhat_next_.noalias() += g_.K3 * z_;
    xhat_next_.noalias() += g_.K4 * r_;
    xhat_.swap(xhat_next_);
    z_.swap(z_next_);
    return r_;
  }

  const State& state_estimate() const noexcept { return xhat_; }
  const Internal& internal_state() const noexcept { return z_; }
  const Gains& gains() const noexcept { return g_; }
  Eigen::Index n() const { return Al_.rows(); }
  Eigen::Index nu() const { return B_.cols(); }
  Eigen::Index p() const { return C_.rows(); }
  Eigen::Index m() const { return g_.m(); }

 private:
  Matrix<Scalar, N, N> Al_;
  Matrix<Scalar, N, NU> B_;
  Matrix<Scalar, P, N> C_;
  Gains g_;
  State xhat_, xhat_next_;
  Internal z_, z_next_;
  Output r_;
};

/// The observer type that fits a plant's dimensions, with M feedback states.
template <typename Scalar, typename Dims, int M>
using ObserverFor = Observer<Scalar, Dims::N, Dims::NU, Dims::P, M>;

}  // namespace sfd
