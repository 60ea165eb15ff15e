#pragma once
/// \file plant_simulator.hpp
/// Steps the true nonlinear sandwich plant (docs/method.md §1.3, eq 13) and reports what a
/// simulation knows but a user cannot measure: the nonlinearity's input, output and
/// branch, and d*(k).

#include <optional>

#include "plant.hpp"

namespace sfd {

/// What one plant step produced at sample k.
template <typename Scalar, typename Dims>
struct PlantStep {
  Vector<Scalar, Dims::P> y;         ///< measured output y(k)
  Scalar x{};                        ///< nonlinearity input x(k) = C1 x1(k)
  Scalar v{};                        ///< nonlinearity output v(k)
  int branch = 0;                    ///< the branch it took (its header numbers them)
  Vector<Scalar, Dims::ND> d_star;   ///< generalised disturbance d*(k) of docs/method.md §1.4
};

/// The plant with its state X = [x1; x2] and the nonlinearity's memory.
/// Branches are decided from the actual x(k), never from a model.
/// Per step: the nonlinearity on x(k), then y(k), then the state update. For fixed
/// sizes step() does not allocate.
template <typename Scalar_, typename Dims_, typename Nonlinearity_ = Backlash<Scalar_>>
class PlantSimulator {
 public:
  using Scalar = Scalar_;
  using Dims = Dims_;
  using Nonlinearity = Nonlinearity_;
  using Plant = SandwichPlant<Scalar, Dims, Nonlinearity>;
  using Step = PlantStep<Scalar, Dims>;
  using State = Vector<Scalar, Dims::N>;
  using Input = Vector<Scalar, Dims::NU>;
  using Disturbance = Vector<Scalar, Dims::Q>;
  using Fault = Vector<Scalar, Dims::NF>;

  /// Throws sfd::Error if the plant is invalid (the problem plant.check() finds). Starts from X(0) = 0.
  explicit PlantSimulator(const Plant& plant) : plant_(checked(plant)), nonlinearity_(plant.nonlinearity) {
    X_.setZero(plant_.n());
    X_next_.setZero(plant_.n());
  }

  /// The simulator, or nothing when plant.check() finds a problem (then written to
  /// *why). The non-throwing way in, for code built without exceptions.
  static std::optional<PlantSimulator> create(const Plant& plant, Problem* why = nullptr) noexcept {
    const Problem e = plant.check();
    if (why) *why = e;
    if (e) return std::nullopt;
    return PlantSimulator(plant);
  }

  /// Restart at X(0) = X0 with the nonlinearity's memory as its parameters set it.
  /// Throws sfd::Error on a wrong size or non-finite entry.
  void reset(const State& X0) {
    detail::raise_if(detail::matrix_problem("X0", X0, plant_.n(), 1));
    X_ = X0;
    nonlinearity_.reset();
  }
  void reset() noexcept {
    X_.setZero(plant_.n());
    nonlinearity_.reset();
  }

  /// Advances one sample with input u(k), disturbance d(k), fault f(k); writes
  /// y(k), x(k), v(k), the branch and d*(k) into `out`. Sizes are not checked here
  /// (hot path); use the checked overload for untrusted sizes.
  void step(const Input& u, const Disturbance& d, const Fault& f, Step& out) noexcept {
    const auto n1 = plant_.n1(), n2 = plant_.n2(), n = plant_.n();
    const auto x1 = X_.template segment<Dims::N1>(0, n1);  // (Eigen's head<Dynamic>(n) does not compile)
    const auto x2 = X_.template segment<Dims::N2>(n1, n2);

    out.x = plant_.C1.transpose().dot(x1);
    const auto b = nonlinearity_.step(out.x);
    out.v = b.v;
    out.branch = b.branch;

    out.y.noalias() = plant_.C2 * x2;
    out.y.noalias() += plant_.Dd * d;
    out.y.noalias() += plant_.Df * f;

    auto uncertain = out.d_star.template segment<Dims::N>(0, n);
    uncertain.noalias() = plant_.dA * X_;
    uncertain.noalias() += plant_.dB * u;
    out.d_star(n) = out.v - plant_.mu_l * out.x;
    out.d_star.template segment<Dims::Q>(n + 1, plant_.q()) = d;

    X_next_ = uncertain;
    X_next_.template segment<Dims::N1>(0, n1).noalias() += plant_.A11 * x1;
    X_next_.template segment<Dims::N1>(0, n1).noalias() += plant_.B11 * u;
    X_next_.template segment<Dims::N2>(n1, n2).noalias() += plant_.A22 * x2;
    X_next_.template segment<Dims::N2>(n1, n2) += out.v * plant_.B22;
    X_next_.noalias() += plant_.E * d;
    X_next_.noalias() += plant_.Bf * f;
    X_.swap(X_next_);
  }

  /// step() with size checks on u, d, f (throws sfd::Error).
  void checked_step(const Input& u, const Disturbance& d, const Fault& f, Step& out) {
    Problem e;
    if ((e = detail::shape_problem("u", u, plant_.nu(), 1)) || (e = detail::shape_problem("d", d, plant_.q(), 1)) ||
        (e = detail::shape_problem("f", f, plant_.nf(), 1)))
      detail::raise_if(e);
    step(u, d, f, out);
  }

  /// A PlantStep with the right sizes, to pass to step().
  Step make_step() const {
    Step s;
    s.y.setZero(plant_.p());
    s.d_star.setZero(plant_.n() + 1 + plant_.q());
    return s;
  }

  const State& state() const noexcept { return X_; }
  const Plant& plant() const noexcept { return plant_; }

 private:
  static const Plant& checked(const Plant& p) {
    detail::raise_if(p.check());
    return p;
  }

  Plant plant_;
  Nonlinearity nonlinearity_;
  State X_;
  State X_next_;
};

}  // namespace sfd
