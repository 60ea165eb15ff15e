#pragma once
/// \file nonlinearity.hpp
/// What the plant asks of the nonlinearity N between its two linear blocks
/// (docs/nonlinearities.md). The observer never sees N: the base model replaces it
/// by the slope mu_l and carries the rest, v − mu_l·x, in d* (docs/method.md §1.4), so
/// every nonlinearity below leaves the error dynamics, indices and designs unchanged.
///
/// A nonlinearity type N provides
///   N::Scalar, N::Params                        its parameters, plain data;
///   Params::check() const noexcept -> Problem   the first bad field, or none;
///   Params::suggested_mu_l() const noexcept     a base slope for the linear model;
///   Params::name                                its "type" in a configuration;
///   explicit N(const Params&)                   throws sfd::Error on bad parameters;
///   N::reset() noexcept                         forget the past: the next step is step 0;
///   N::step(Scalar x) noexcept                  v(k) = N(x(k), memory) and the branch
///                                               taken, as a NonlinearityOutput (or a
///                                               type derived from it); no allocation;
///   N::params() const noexcept                  the parameters.
/// Implementations: Backlash (the default), DeadZone, Saturation, TanhSaturation,
/// PrandtlIshlinskii, and AnyNonlinearity, the run-time choice among them.

#include <type_traits>
#include <utility>

namespace sfd {

/// One step of a nonlinearity: its output v(k) and which branch of its definition
/// gave it (numbered in each type's header; 0 for a smooth one with no branches).
template <typename Scalar>
struct NonlinearityOutput {
  Scalar v;
  int branch;
};

/// True when N has the members above with the right types (a compile-time check the
/// plant and simulator make, so a wrong type fails with one message).
template <typename N, typename = void>
struct is_nonlinearity : std::false_type {};
template <typename N>
struct is_nonlinearity<
    N, std::void_t<typename N::Scalar, typename N::Params, decltype(std::declval<N&>().reset()),
                   decltype(std::declval<const typename N::Params&>().check()),
                   decltype(std::declval<const typename N::Params&>().suggested_mu_l())>>
    : std::bool_constant<
          std::is_constructible_v<N, const typename N::Params&> &&
          std::is_convertible_v<decltype(std::declval<N&>().step(std::declval<typename N::Scalar>())),
                                NonlinearityOutput<typename N::Scalar>>> {};

}  // namespace sfd
