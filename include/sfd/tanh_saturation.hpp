#pragma once
/// \file tanh_saturation.hpp
/// A smooth saturation (docs/nonlinearities.md §4), for actuators that round off into
/// their limits instead of hitting them. Memoryless, slope `slope` at x = 0, and
/// approaching `upper` and `lower` (upper > 0 > lower):
///   v = upper · tanh(slope·x / upper)   for x >= 0,
///   v = |lower| · tanh(slope·x / |lower|) for x < 0.
/// Branch 0 always: the curve has no zones.

#include <cmath>

#include "detail/checks.hpp"
#include "nonlinearity.hpp"

namespace sfd {

/// Parameters of a tanh saturation. Invariant after validate(): lower < 0 < upper,
/// slope > 0, all finite.
template <typename Scalar>
struct TanhSaturationParams {
  Scalar lower = Scalar(-1);  ///< the output's lower asymptote
  Scalar upper = Scalar(1);   ///< the output's upper asymptote
  Scalar slope = Scalar(1);   ///< slope at x = 0

  static constexpr const char* name = "tanh_saturation";

  /// The slope at the origin: the curve's slope for small inputs.
  Scalar suggested_mu_l() const noexcept { return slope; }

  /// The first bad field (scope "tanh_saturation"), or no problem. Never throws.
  Problem check() const noexcept {
    Problem p;
    if ((p = detail::scalar_problem("lower", lower)) || (p = detail::scalar_problem("upper", upper)) ||
        (p = detail::scalar_problem("slope", slope)))
      return p.within(name);
    if (!(upper > 0)) return Problem::range("upper", "must be > 0", double(upper)).within(name);
    if (!(lower < 0)) return Problem::range("lower", "must be < 0", double(lower)).within(name);
    if (!(slope > 0)) return Problem::range("slope", "must be > 0", double(slope)).within(name);
    return {};
  }
  void validate() const { detail::raise_if(check()); }
};

template <typename Scalar_>
class TanhSaturation {
 public:
  using Scalar = Scalar_;
  using Params = TanhSaturationParams<Scalar>;

  /// Throws sfd::Error if `params` is invalid.
  explicit TanhSaturation(const Params& params) : p_(params) { p_.validate(); }

  void reset() noexcept {}

  NonlinearityOutput<Scalar> step(Scalar x) const noexcept {
    using std::tanh;
    const Scalar limit = x >= 0 ? p_.upper : -p_.lower;
    return {limit * tanh(p_.slope * x / limit), 0};
  }

  const Params& params() const noexcept { return p_; }

 private:
  Params p_;
};

}  // namespace sfd
