#pragma once
/// \file dead_zone.hpp
/// An asymmetric dead zone (docs/nonlinearities.md §2): a valve spool's overlap, a
/// clutch's free travel. Memoryless:
///   v = m_right (x − right)   if x > right        (branch 1)
///   v = 0                     if −left ≤ x ≤ right (branch 2, inside the band)
///   v = m_left (x + left)     if x < −left        (branch 3)

#include "detail/checks.hpp"
#include "nonlinearity.hpp"

namespace sfd {

/// Parameters of a dead zone. Invariant after validate(): right, left >= 0,
/// m_right, m_left > 0, all finite.
template <typename Scalar>
struct DeadZoneParams {
  Scalar right = Scalar(0);    ///< upper edge of the band
  Scalar left = Scalar(0);     ///< the band's lower edge is −left
  Scalar m_right = Scalar(1);  ///< slope beyond the upper edge
  Scalar m_left = Scalar(1);   ///< slope beyond the lower edge

  static constexpr const char* name = "dead_zone";

  /// The mean outer slope (m_right + m_left)/2: the slope for motion well outside the band.
  Scalar suggested_mu_l() const noexcept { return (m_right + m_left) / Scalar(2); }

  /// The first bad field (scope "dead_zone"), or no problem. Never throws.
  Problem check() const noexcept {
    Problem p;
    if ((p = detail::scalar_problem("right", right)) || (p = detail::scalar_problem("left", left)) ||
        (p = detail::scalar_problem("m_right", m_right)) || (p = detail::scalar_problem("m_left", m_left)))
      return p.within(name);
    if (right < 0) return Problem::range("right", "must be >= 0", double(right)).within(name);
    if (left < 0) return Problem::range("left", "must be >= 0", double(left)).within(name);
    if (!(m_right > 0)) return Problem::range("m_right", "must be > 0", double(m_right)).within(name);
    if (!(m_left > 0)) return Problem::range("m_left", "must be > 0", double(m_left)).within(name);
    return {};
  }
  void validate() const { detail::raise_if(check()); }
};

enum class DeadZoneBranch : int { Above = 1, Inside = 2, Below = 3 };

template <typename Scalar_>
class DeadZone {
 public:
  using Scalar = Scalar_;
  using Params = DeadZoneParams<Scalar>;

  /// Throws sfd::Error if `params` is invalid.
  explicit DeadZone(const Params& params) : p_(params) { p_.validate(); }

  void reset() noexcept {}

  NonlinearityOutput<Scalar> step(Scalar x) const noexcept {
    if (x > p_.right) return {p_.m_right * (x - p_.right), int(DeadZoneBranch::Above)};
    if (x < -p_.left) return {p_.m_left * (x + p_.left), int(DeadZoneBranch::Below)};
    return {Scalar(0), int(DeadZoneBranch::Inside)};
  }

  const Params& params() const noexcept { return p_; }

 private:
  Params p_;
};

}  // namespace sfd
