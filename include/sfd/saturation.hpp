#pragma once
/// \file saturation.hpp
/// A hard saturation with asymmetric limits (docs/nonlinearities.md §3): an amplifier's
/// rails, a valve fully open or shut. Memoryless:
///   v = upper       if slope·x > upper   (branch 1)
///   v = slope·x     otherwise            (branch 2, the linear zone)
///   v = lower       if slope·x < lower   (branch 3)

#include "detail/checks.hpp"
#include "nonlinearity.hpp"

namespace sfd {

/// Parameters of a saturation. Invariant after validate(): lower < upper, slope > 0,
/// all finite.
template <typename Scalar>
struct SaturationParams {
  Scalar lower = Scalar(-1);  ///< lowest output
  Scalar upper = Scalar(1);   ///< highest output
  Scalar slope = Scalar(1);   ///< slope of the linear zone

  static constexpr const char* name = "saturation";

  /// The linear zone's slope: exact while the input stays inside it.
  Scalar suggested_mu_l() const noexcept { return slope; }

  /// The first bad field (scope "saturation"), or no problem. Never throws.
  Problem check() const noexcept {
    Problem p;
    if ((p = detail::scalar_problem("lower", lower)) || (p = detail::scalar_problem("upper", upper)) ||
        (p = detail::scalar_problem("slope", slope)))
      return p.within(name);
    if (!(upper > lower)) return Problem::range("upper", "must be > lower", double(upper)).within(name);
    if (!(slope > 0)) return Problem::range("slope", "must be > 0", double(slope)).within(name);
    return {};
  }
  void validate() const { detail::raise_if(check()); }
};

enum class SaturationBranch : int { Upper = 1, Linear = 2, Lower = 3 };

template <typename Scalar_>
class Saturation {
 public:
  using Scalar = Scalar_;
  using Params = SaturationParams<Scalar>;

  /// Throws sfd::Error if `params` is invalid.
  explicit Saturation(const Params& params) : p_(params) { p_.validate(); }

  void reset() noexcept {}

  NonlinearityOutput<Scalar> step(Scalar x) const noexcept {
    const Scalar v = p_.slope * x;
    if (v > p_.upper) return {p_.upper, int(SaturationBranch::Upper)};
    if (v < p_.lower) return {p_.lower, int(SaturationBranch::Lower)};
    return {v, int(SaturationBranch::Linear)};
  }

  const Params& params() const noexcept { return p_; }

 private:
  Params p_;
};

}  // namespace sfd
