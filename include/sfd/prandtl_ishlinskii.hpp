#pragma once
/// \file prandtl_ishlinskii.hpp
/// A Prandtl–Ishlinskii hysteresis (docs/nonlinearities.md §5): piezo stacks, gears with
/// friction, any loop made of backlash-like plays of several widths. With plays of
/// radii r_i and weights w_i,
///   z_i(k) = max(x(k) − r_i, min(x(k) + r_i, z_i(k−1)))   (the play operator),
///   v(k)   = p0·x(k) + Σ_i w_i z_i(k),
/// from z_i(−1) = initial_i. One play (p0 = 0, weight m, radius D) is the symmetric
/// backlash of backlash.hpp when it starts inside its gap. Branch: the number of plays
/// that moved at this step (0: every play held its output).

#include <algorithm>

#include "detail/checks.hpp"
#include "nonlinearity.hpp"
#include "types.hpp"

namespace sfd {

/// Parameters of a Prandtl–Ishlinskii operator with `Plays` plays (Dynamic: chosen at
/// run time). Invariant after validate(): at least one play, radii >= 0, weights > 0,
/// p0 >= 0, the three vectors of one size, all finite.
template <typename Scalar, int Plays = Dynamic>
struct PrandtlIshlinskiiParams {
  using Plays_ = Vector<Scalar, Plays>;
  Scalar p0 = Scalar(0);                                      ///< weight of the direct path p0·x
  Plays_ radii = Plays_::Zero(Plays == Dynamic ? 0 : Plays);    ///< r_i, each play's half-width
  Plays_ weights = Plays_::Zero(Plays == Dynamic ? 0 : Plays);  ///< w_i
  Plays_ initial = Plays_::Zero(Plays == Dynamic ? 0 : Plays);  ///< z_i(−1)

  static constexpr const char* name = "prandtl_ishlinskii";

  Eigen::Index plays() const noexcept { return radii.size(); }

  /// p0 + Σ w_i, the slope once every play is driven (as backlash's m): the slope of a
  /// large, one-way motion. Smaller motions see p0 plus the plays narrower than them.
  Scalar suggested_mu_l() const noexcept { return p0 + weights.sum(); }

  /// The first bad field (scope "prandtl_ishlinskii"), or no problem. Never throws.
  Problem check() const noexcept {
    const Eigen::Index n = radii.size();
    if (n < 1) return Problem::empty("radii", "needs at least one play").within(name);
    Problem p;
    if ((p = detail::scalar_problem("p0", p0)) || (p = detail::matrix_problem("radii", radii, n, 1)) ||
        (p = detail::matrix_problem("weights", weights, n, 1)) ||
        (p = detail::matrix_problem("initial", initial, n, 1)))
      return p.within(name);
    if (p0 < 0) return Problem::range("p0", "must be >= 0", double(p0)).within(name);
    for (Eigen::Index i = 0; i < n; ++i) {
      if (radii(i) < 0) return Problem::range("radii", "must be >= 0", double(radii(i))).within(name);
      if (!(weights(i) > 0)) return Problem::range("weights", "must be > 0", double(weights(i))).within(name);
    }
    return {};
  }
  void validate() const { detail::raise_if(check()); }
};

template <typename Scalar_, int Plays = Dynamic>
class PrandtlIshlinskii {
 public:
  using Scalar = Scalar_;
  using Params = PrandtlIshlinskiiParams<Scalar, Plays>;

  /// Throws sfd::Error if `params` is invalid.
  explicit PrandtlIshlinskii(const Params& params) : p_(params) {
    p_.validate();
    reset();
  }

  /// z_i = initial_i again.
  void reset() noexcept { z_ = p_.initial; }

  NonlinearityOutput<Scalar> step(Scalar x) noexcept {
    Scalar v = p_.p0 * x;
    int moved = 0;
    for (Eigen::Index i = 0; i < z_.size(); ++i) {
      const Scalar z = std::max(x - p_.radii(i), std::min(x + p_.radii(i), z_(i)));
      moved += z != z_(i);
      z_(i) = z;
      v += p_.weights(i) * z;
    }
    return {v, moved};
  }

  /// The plays' outputs z_i(k) after the last step.
  const Vector<Scalar, Plays>& plays() const noexcept { return z_; }
  const Params& params() const noexcept { return p_; }

 private:
  Params p_;
  Vector<Scalar, Plays> z_;
};

}  // namespace sfd
