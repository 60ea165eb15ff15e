#pragma once
/// \file observer.hpp
/// The dynamic robust observer of docs/method.md §2 (paper eqs 14–15); m = 0 is the
/// conventional observer.

#include <optional>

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

  /// The first problem with n states and p outputs (sizes, non-finite entries); never throws.
  Problem check(Eigen::Index n, Eigen::Index p) const noexcept {
    const Eigen::Index m_ = K1.rows();
    Problem e;
    if ((e = detail::matrix_problem("K1", K1, m_, m_)) || (e = detail::matrix_problem("K2", K2, m_, p)) ||
        (e = detail::matrix_problem("K3", K3, n, m_)) || (e = detail::matrix_problem("K4", K4, n, p)))
      return e;
    return {};
  }

  /// check(), thrown as sfd::Error naming the gain.
  void validate(Eigen::Index n, Eigen::Index p) const { detail::raise_if(check(n, p)); }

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

/// Compile-time sizes of an observer, each a number or Dynamic (run time): n
/// states of the base model, nu inputs, p outputs, m states of the dynamic
/// feedback (0: the conventional observer).
template <int N_, int NU_, int P_, int M_>
struct ObserverDims {
  static constexpr int N = N_, NU = NU_, P = P_, M = M_;
};
using DynamicObserverDims = ObserverDims<Dynamic, Dynamic, Dynamic, Dynamic>;

/// Gains with every size known at run time only.
using DynamicGains = ObserverGains<double, Dynamic, Dynamic, Dynamic>;

/// r(k) = y(k) − C x̂(k);  z(k+1) = K1 z + K2 r;  x̂(k+1) = Al x̂ + B u + K3 z + K4 r.
/// Starts from x̂(0) = 0, z(0) = 0. For fixed sizes step() does not allocate;
/// for Dynamic sizes it does not allocate either once constructed.
template <typename Scalar_, typename Dims_>
class Observer {
 public:
  using Scalar = Scalar_;
  using Dims = Dims_;
  static constexpr int N = Dims::N, NU = Dims::NU, P = Dims::P, M = Dims::M;
  using Gains = ObserverGains<Scalar, N, P, M>;
  using State = Vector<Scalar, N>;
  using Input = Vector<Scalar, NU>;
  using Output = Vector<Scalar, P>;
  using Internal = Vector<Scalar, M>;

  /// The first problem with these matrices (sizes against each other and against
  /// the compile-time sizes, non-finite entries), or none. Never throws.
  template <typename DA, typename DB, typename DC>
  static Problem check(const Eigen::MatrixBase<DA>& Al, const Eigen::MatrixBase<DB>& B,
                       const Eigen::MatrixBase<DC>& C, const Gains& gains) noexcept {
    const Eigen::Index n = N == Dynamic ? Al.rows() : N;
    const Eigen::Index nu = NU == Dynamic ? B.cols() : NU;
    const Eigen::Index p = P == Dynamic ? C.rows() : P;
    if (n < 1) return Problem::empty("Al", "the observer needs at least one state");
    Problem e;
    if ((e = detail::matrix_problem("Al", Al, n, n)) || (e = detail::matrix_problem("B", B, n, nu)) ||
        (e = detail::matrix_problem("C", C, p, n)) || (e = gains.check(n, p)))
      return e;
    return {};
  }

  /// The observer, or nothing when check() finds a problem (then written to *why).
  /// The non-throwing way in, for code built without exceptions.
  template <typename DA, typename DB, typename DC>
  static std::optional<Observer> create(const Eigen::MatrixBase<DA>& Al, const Eigen::MatrixBase<DB>& B,
                                        const Eigen::MatrixBase<DC>& C, const Gains& gains,
                                        Problem* why = nullptr) noexcept {
    const Problem e = check(Al, B, C, gains);
    if (why) *why = e;
    if (e) return std::nullopt;
    return Observer(Checked{}, Al, B, C, gains);
  }

  /// Throws sfd::Error on inconsistent sizes or non-finite entries (the problem check() finds).
  template <typename DA, typename DB, typename DC>
  Observer(const Eigen::MatrixBase<DA>& Al, const Eigen::MatrixBase<DB>& B, const Eigen::MatrixBase<DC>& C,
           const Gains& gains)
      : Observer(checked(check(Al, B, C, gains)), Al, B, C, gains) {}

  /// Observer on the base-zone model of a plant (docs/method.md §1.4).
  template <typename Dims>
  Observer(const NominalModel<Scalar, Dims>& model, const Gains& gains) : Observer(model.Al, model.B, model.C, gains) {}

  /// Back to x̂ = 0, z = 0.
  void reset() noexcept {
    xhat_.setZero(Al_.rows());
    xhat_next_.setZero(Al_.rows());
    z_.setZero(g_.m());
    z_next_.setZero(g_.m());
    r_.setZero(C_.rows());
  }

  /// One sample: returns r(k) and advances to k+1. Sizes are not checked (hot path).
  const Output& step(const Input& u, const Output& y) noexcept {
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
  /// x̂ −= dx: how RecentredObserver moves the estimate's drift out (recentred_observer.hpp).
  template <typename D>
  void shift_estimate(const Eigen::MatrixBase<D>& dx) noexcept {
    xhat_ -= dx;
  }
  const Internal& internal_state() const noexcept { return z_; }
  /// x̂ and z set, so that a record filtered in pieces goes on where the last piece ended.
  template <typename DX, typename DZ>
  void set_state(const Eigen::MatrixBase<DX>& xhat, const Eigen::MatrixBase<DZ>& z) noexcept {
    xhat_ = xhat;
    z_ = z;
  }
  const Gains& gains() const noexcept { return g_; }
  Eigen::Index n() const { return Al_.rows(); }
  Eigen::Index nu() const { return B_.cols(); }
  Eigen::Index p() const { return C_.rows(); }
  Eigen::Index m() const { return g_.m(); }

 private:
  struct Checked {};  // the inputs passed check()
  static Checked checked(const Problem& e) {
    detail::raise_if(e);
    return {};
  }
  template <typename DA, typename DB, typename DC>
  Observer(Checked, const Eigen::MatrixBase<DA>& Al, const Eigen::MatrixBase<DB>& B, const Eigen::MatrixBase<DC>& C,
           const Gains& gains)
      : Al_(Al), B_(B), C_(C), g_(gains) {
    reset();
  }

  Matrix<Scalar, N, N> Al_;
  Matrix<Scalar, N, NU> B_;
  Matrix<Scalar, P, N> C_;
  Gains g_;
  State xhat_, xhat_next_;
  Internal z_, z_next_;
  Output r_;
};

/// Every size known at run time only.
template <typename Scalar = double>
using DynamicObserver = Observer<Scalar, DynamicObserverDims>;

/// The observer type that fits a plant's dimensions, with M feedback states.
template <typename Scalar, typename PlantDims_, int M>
using ObserverFor = Observer<Scalar, ObserverDims<PlantDims_::N, PlantDims_::NU, PlantDims_::P, M>>;

}  // namespace sfd
