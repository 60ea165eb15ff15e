#pragma once
/// \file backlash.hpp
/// The backlash (play) nonlinearity of docs/method.md §1.1, paper eqs (5)–(9). With
/// x(k) its input and v(k) its output:
///   driving up   (branch 1):  v = m1 (x − D1)   if x(k) > x(k−1) and x > v(k−1)/m1 + D1,
///   driving down (branch 3):  v = m2 (x + D2)   if x(k) < x(k−1) and x < v(k−1)/m2 − D2,
///   memory       (branch 2):  v = v(k−1)        otherwise.

#include "detail/checks.hpp"
#include "nonlinearity.hpp"

namespace sfd {

/// Parameters of an asymmetric backlash. Invariant after validate():
/// m1, m2 > 0, D1, D2 >= 0, all finite.
template <typename Scalar>
struct BacklashParams {
  Scalar m1 = Scalar(1);  ///< slope while driving up
  Scalar m2 = Scalar(1);  ///< slope while driving down
  Scalar D1 = Scalar(0);  ///< gap while driving up
  Scalar D2 = Scalar(0);  ///< gap while driving down
  Scalar v0 = Scalar(0);  ///< initial output memory v(-1)

  static constexpr const char* name = "backlash";

  /// The mean driving slope (m1 + m2)/2, for a plant without signals to fit on. The tools
  /// take mu_l = 1 for a plant given by "backlash" (as before nonlinearities were general)
  /// and fit it to the configured motion for one given by "nonlinearity"
  /// (docs/nonlinearities.md §6).
  Scalar suggested_mu_l() const noexcept { return (m1 + m2) / Scalar(2); }

  /// The first bad field (scope "backlash"), or no problem. Never throws.
  Problem check() const noexcept {
    Problem p;
    if ((p = detail::scalar_problem("m1", m1)) || (p = detail::scalar_problem("m2", m2)) ||
        (p = detail::scalar_problem("D1", D1)) || (p = detail::scalar_problem("D2", D2)) ||
        (p = detail::scalar_problem("v0", v0)))
      return p.within("backlash");
    if (!(m1 > 0)) return Problem::range("m1", "must be > 0", static_cast<double>(m1)).within("backlash");
    if (!(m2 > 0)) return Problem::range("m2", "must be > 0", static_cast<double>(m2)).within("backlash");
    if (D1 < 0) return Problem::range("D1", "must be >= 0", static_cast<double>(D1)).within("backlash");
    if (D2 < 0) return Problem::range("D2", "must be >= 0", static_cast<double>(D2)).within("backlash");
    return {};
  }

  /// Throws sfd::Error naming the first bad field as "backlash.<name>".
  void validate() const { detail::raise_if(check()); }
};

/// Zone numbers as in docs/method.md §1.1.
enum class BacklashZone : int { DrivingUp = 1, Memory = 2, DrivingDown = 3 };

/// One backlash step: v(k) = mu(k) x(k) + phi(k) in every zone; branch = int(zone).
template <typename Scalar>
struct BacklashOutput : NonlinearityOutput<Scalar> {
  BacklashZone zone;
  Scalar mu;
  Scalar phi;
};

/// Backlash with its memory x(k-1), v(k-1). The first step takes x(-1) = x(0),
/// so it never starts in a driving zone.
template <typename Scalar_>
class Backlash {
 public:
  using Scalar = Scalar_;
  using Params = BacklashParams<Scalar>;

  /// Throws sfd::Error if `params` is invalid.
  explicit Backlash(const BacklashParams<Scalar>& params) : p_(params) {
    p_.validate();
    reset();
  }

  /// Forget the past: the next step is step 0 again, with v(-1) = params.v0.
  void reset() noexcept {
    started_ = false;
    v_prev_ = p_.v0;
    x_prev_ = Scalar(0);
  }

  /// Zone table of docs/method.md §1.1 applied to x(k); updates the memory.
  BacklashOutput<Scalar> step(Scalar x) noexcept {
    if (!started_) {
      x_prev_ = x;
      started_ = true;
    }
    const Scalar dx = x - x_prev_;
    BacklashOutput<Scalar> out;
    if (dx > 0 && x > v_prev_ / p_.m1 + p_.D1) {
      out = make(p_.m1 * (x - p_.D1), BacklashZone::DrivingUp, p_.m1, -p_.m1 * p_.D1);
    } else if (dx < 0 && x < v_prev_ / p_.m2 - p_.D2) {
      out = make(p_.m2 * (x + p_.D2), BacklashZone::DrivingDown, p_.m2, p_.m2 * p_.D2);
    } else {
      out = make(v_prev_, BacklashZone::Memory, Scalar(0), v_prev_);
    }
    x_prev_ = x;
    v_prev_ = out.v;
    return out;
  }

  const BacklashParams<Scalar>& params() const noexcept { return p_; }

 private:
  static BacklashOutput<Scalar> make(Scalar v, BacklashZone zone, Scalar mu, Scalar phi) noexcept {
    return {{v, static_cast<int>(zone)}, zone, mu, phi};
  }

  BacklashParams<Scalar> p_;
  Scalar x_prev_{};
  Scalar v_prev_{};
  bool started_ = false;
};

}  // namespace sfd
