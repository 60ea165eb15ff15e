#pragma once
/// \file any_nonlinearity.hpp
/// The nonlinearity chosen at run time (what the tools read from a configuration): one
/// of the types of nonlinearity.hpp, behind the same interface. Stepping it costs one
/// dispatch and gives exactly the numbers of the type it holds.

#include <variant>

#include "backlash.hpp"
#include "dead_zone.hpp"
#include "nonlinearity.hpp"
#include "prandtl_ishlinskii.hpp"
#include "saturation.hpp"
#include "tanh_saturation.hpp"

namespace sfd {

/// The parameters of any one nonlinearity type; a backlash with default parameters
/// unless set.
template <typename Scalar>
struct AnyNonlinearityParams {
  using Variant = std::variant<BacklashParams<Scalar>, DeadZoneParams<Scalar>, SaturationParams<Scalar>,
                               TanhSaturationParams<Scalar>, PrandtlIshlinskiiParams<Scalar>>;
  Variant value;

  AnyNonlinearityParams() = default;
  template <typename P, typename = std::enable_if_t<std::is_constructible_v<Variant, P>>>
  AnyNonlinearityParams(P params) : value(std::move(params)) {}  // NOLINT: implicit on purpose

  /// The held type's configuration name ("backlash", "dead_zone", …).
  const char* type_name() const noexcept {
    return std::visit([](const auto& p) { return std::decay_t<decltype(p)>::name; }, value);
  }
  Scalar suggested_mu_l() const noexcept {
    return std::visit([](const auto& p) { return p.suggested_mu_l(); }, value);
  }
  /// The held parameters' first problem, scoped by their type's name.
  Problem check() const noexcept {
    return std::visit([](const auto& p) { return p.check(); }, value);
  }
  void validate() const { detail::raise_if(check()); }

  /// The held parameters, or nullptr when they are of another type.
  template <typename P>
  const P* get_if() const noexcept {
    return std::get_if<P>(&value);
  }
};

template <typename Scalar_>
class AnyNonlinearity {
 public:
  using Scalar = Scalar_;
  using Params = AnyNonlinearityParams<Scalar>;

  /// Throws sfd::Error if `params` is invalid.
  explicit AnyNonlinearity(const Params& params) : p_(params), held_(make(params.value)) {}

  void reset() noexcept {
    std::visit([](auto& n) { n.reset(); }, held_);
  }

  NonlinearityOutput<Scalar> step(Scalar x) noexcept {
    return std::visit(
        [x](auto& n) {
          const auto o = n.step(x);
          return NonlinearityOutput<Scalar>{o.v, o.branch};
        },
        held_);
  }

  const Params& params() const noexcept { return p_; }

 private:
  using Held = std::variant<Backlash<Scalar>, DeadZone<Scalar>, Saturation<Scalar>, TanhSaturation<Scalar>,
                            PrandtlIshlinskii<Scalar>>;
  static Held make(const typename Params::Variant& v) {
    return std::visit(
        [](const auto& p) -> Held {
          using P = std::decay_t<decltype(p)>;
          if constexpr (std::is_same_v<P, BacklashParams<Scalar>>) return Backlash<Scalar>(p);
          else if constexpr (std::is_same_v<P, DeadZoneParams<Scalar>>) return DeadZone<Scalar>(p);
          else if constexpr (std::is_same_v<P, SaturationParams<Scalar>>) return Saturation<Scalar>(p);
          else if constexpr (std::is_same_v<P, TanhSaturationParams<Scalar>>) return TanhSaturation<Scalar>(p);
          else return PrandtlIshlinskii<Scalar>(p);
        },
        v);
  }

  Params p_;
  Held held_;
};

}  // namespace sfd
