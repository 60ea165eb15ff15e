#pragma once
/// \file state_space.hpp
/// A discrete-time LTI system (A, B, C, D) with run-time sizes and its sample
/// time, as python-control's `dt` and MATLAB's `Ts`.

#include <utility>

#include "band.hpp"
#include "detail/checks.hpp"
#include "types.hpp"

namespace sfd {

/// x(k+1) = A x + B w,  e(k) = C x + D w, sampled every dt seconds.
/// A n×n, B n×nw, C ne×n, D ne×nw.
template <typename Scalar_>
struct StateSpace {
  using Scalar = Scalar_;
  using Mat = Matrix<Scalar, Dynamic, Dynamic>;
  Mat A, B, C, D;
  double dt = 0;  ///< the sample time T [s]

  /// Empty, without a sample time: validate() refuses it until one is set.
  StateSpace() = default;
  StateSpace(Mat A_, Mat B_, Mat C_, Mat D_, double dt_)
      : A(std::move(A_)), B(std::move(B_)), C(std::move(C_)), D(std::move(D_)), dt(dt_) {}

  /// Throws sfd::Error unless the sizes agree, all entries are finite and dt > 0.
  void validate() const {
    const auto n = A.rows();
    detail::check_matrix("A", A, n, n);
    detail::check_matrix("B", B, n, B.cols());
    detail::check_matrix("C", C, C.rows(), n);
    detail::check_matrix("D", D, C.rows(), B.cols());
    check_sample_time(dt);
  }
  /// The dual system (Aᵀ, Cᵀ, Bᵀ, Dᵀ): its response is the transpose, same norms.
  StateSpace transposed() const { return {A.transpose(), C.transpose(), B.transpose(), D.transpose(), dt}; }
};

}  // namespace sfd
