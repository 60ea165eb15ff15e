#pragma once
/// \file recentred_observer.hpp
/// The observer of observer.hpp for models with a free direction (Al V = V: a
/// motor's angle, a pole at z = 1), computed so that its rounding error does not
/// grow with the size of y (docs/method.md §4.8).
///
/// The observer's recursion is linear and Al V = V, so for any c the pair
/// (x̂ − V c, y − C V c) follows the same recursion and gives the same r and z.
/// After every sample the estimate's component along V (W x̂, W V = I) is moved
/// into c: x̂ holds only what does not drift, and c, the distance travelled, is
/// kept as an unevaluated sum of two Scalars (hi + lo, exact to about ε²|c|).
/// The only rounding that still scales with |y| is fl(C V c) once per sample,
/// the size of rounding y itself to Scalar; in the plain form the same rounding
/// enters x̂ every sample and accumulates through the slow error dynamics.

#include <algorithm>
#include <cmath>
#include <optional>

#include "detail/checks.hpp"
#include "observer.hpp"

namespace sfd {

template <typename Scalar_, typename Dims_, int K_>
class RecentredObserver {
 public:
  using Base = Observer<Scalar_, Dims_>;
  using Scalar = Scalar_;
  using Dims = Dims_;
  static constexpr int N = Dims::N, NU = Dims::NU, P = Dims::P, M = Dims::M, K = K_;
  using Gains = typename Base::Gains;
  using State = typename Base::State;
  using Input = typename Base::Input;
  using Output = typename Base::Output;
  using Directions = Matrix<Scalar, N, K>;   ///< V: Al V = V
  using Coordinates = Matrix<Scalar, K, N>;  ///< W: W V = I
  using Offset = Vector<Scalar, K>;

  /// Base::check(), and V, W of the right sizes with Al V = V and W V = I to a few
  /// ulps of Scalar (exactly, for the rounding claim: sfd-embed checks that on the
  /// rounded arrays). Never throws.
  template <typename DA, typename DB, typename DC, typename DV, typename DW>
  static Problem check(const Eigen::MatrixBase<DA>& Al, const Eigen::MatrixBase<DB>& B,
                       const Eigen::MatrixBase<DC>& C, const Gains& gains, const Eigen::MatrixBase<DV>& V,
                       const Eigen::MatrixBase<DW>& W) noexcept {
    if (Problem e = Base::check(Al, B, C, gains)) return e;
    const Eigen::Index n = Al.rows(), k = K == Dynamic ? V.cols() : K;
    Problem e;
    if ((e = detail::matrix_problem("V", V, n, k)) || (e = detail::matrix_problem("W", W, k, n))) return e;
    const Scalar tol = Scalar(16) * Eigen::NumTraits<Scalar>::epsilon();
    const Matrix<Scalar, N, K> drift = Al * V - V;
    const Matrix<Scalar, K, K> WV = W * V;
    const Scalar al = Al.cwiseAbs().maxCoeff();
    for (Eigen::Index j = 0; j < k; ++j) {
      Scalar scale = 0, off = 0;
      for (Eigen::Index i = 0; i < n; ++i) {
        scale = std::max(scale, std::abs(V(i, j)));
        off = std::max(off, std::abs(drift(i, j)));
      }
      if (!(scale > 0)) return Problem::range("V", "columns must not be zero", static_cast<double>(j));
      if (!(off <= tol * scale * (1 + al)))
        return Problem::range("V", "must be free directions of Al (Al V = V)", static_cast<double>(j));
      for (Eigen::Index i = 0; i < k; ++i)
        if (!(std::abs(WV(i, j) - Scalar(i == j)) <= tol * Scalar(n)))
          return Problem::range("W", "must be a left inverse of V (W V = I)", static_cast<double>(i));
    }
    return {};
  }

  /// The observer, or nothing when check() finds a problem (then written to *why).
  template <typename DA, typename DB, typename DC, typename DV, typename DW>
  static std::optional<RecentredObserver> create(const Eigen::MatrixBase<DA>& Al, const Eigen::MatrixBase<DB>& B,
                                                 const Eigen::MatrixBase<DC>& C, const Gains& gains,
                                                 const Eigen::MatrixBase<DV>& V, const Eigen::MatrixBase<DW>& W,
                                                 Problem* why = nullptr) noexcept {
    const Problem e = check(Al, B, C, gains, V, W);
    if (why) *why = e;
    if (e) return std::nullopt;
    return RecentredObserver(*Base::create(Al, B, C, gains), C, V, W);
  }

  /// Back to x̂ = 0, z = 0, c = 0.
  void reset() noexcept {
    base_.reset();
    hi_.setZero(V_.cols());
    lo_.setZero(V_.cols());
  }

  /// One sample: r(k) of the observer on (u, y), then the drift moved into c.
  const Output& step(const Input& u, const Output& y) noexcept {
    shifted_ = y;
    shifted_.noalias() -= CV_ * hi_;
    shifted_.noalias() -= CV_ * lo_;
    const Output& r = base_.step(u, shifted_);
    delta_.noalias() = W_ * base_.state_estimate();
    move_.noalias() = V_ * delta_;
    base_.shift_estimate(move_);
    for (Eigen::Index i = 0; i < delta_.size(); ++i) {
      // hi + delta exactly as s + t (Knuth's two-sum), t gathered in lo
      const Scalar s = hi_(i) + delta_(i), b = s - hi_(i);
      lo_(i) += (hi_(i) - (s - b)) + (delta_(i) - b);
      hi_(i) = s + lo_(i);
      lo_(i) -= hi_(i) - s;
    }
    return r;
  }

  /// The estimate without its free part: the whole estimate is this + V·offset().
  const State& state_estimate() const noexcept { return base_.state_estimate(); }
  /// c (rounded to one Scalar): how far the estimate has moved along each free direction.
  Offset offset() const noexcept { return hi_ + lo_; }
  const typename Base::Internal& internal_state() const noexcept { return base_.internal_state(); }
  Eigen::Index free_directions() const noexcept { return V_.cols(); }

 private:
  template <typename DC, typename DV, typename DW>
  RecentredObserver(Base base, const Eigen::MatrixBase<DC>& C, const Eigen::MatrixBase<DV>& V,
                    const Eigen::MatrixBase<DW>& W)
      : base_(std::move(base)), V_(V), W_(W), CV_(C * V) {
    shifted_.setZero(C.rows());
    delta_.setZero(V.cols());
    move_.setZero(V.rows());
    reset();
  }

  Base base_;
  Directions V_;
  Coordinates W_;
  Matrix<Scalar, P, K> CV_;
  Offset hi_, lo_, delta_;
  Output shifted_;
  State move_;
};

}  // namespace sfd
