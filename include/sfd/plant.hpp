#pragma once
/// \file plant.hpp
/// The sandwich plant L1 – nonlinearity – L2 as plain data (docs/method.md §1.2–1.3), and
/// its base-zone linear model with the nonlinearity as a disturbance (docs/method.md §1.4).

#include "backlash.hpp"
#include "detail/checks.hpp"
#include "nonlinearity.hpp"
#include "types.hpp"

namespace sfd {

/// Compile-time sizes of a sandwich plant; any of them may be Dynamic.
/// N1, N2: states of L1, L2; NU: inputs; P: outputs; Q: disturbances; NF: faults.
template <int N1_, int N2_, int NU_, int P_, int Q_, int NF_>
struct PlantDims {
  static constexpr int N1 = N1_;
  static constexpr int N2 = N2_;
  static constexpr int NU = NU_;
  static constexpr int P = P_;
  static constexpr int Q = Q_;
  static constexpr int NF = NF_;
  static constexpr int N = detail::add_dims(N1, N2);                    ///< n = n1 + n2
  static constexpr int ND = detail::add_dims(detail::add_dims(N, 1), Q);  ///< size of d*: n + 1 + q
};

/// All sizes chosen at run time (what the CLI uses).
using DynamicDims = PlantDims<Dynamic, Dynamic, Dynamic, Dynamic, Dynamic, Dynamic>;

/// The true plant of docs/method.md §1.3, eq (13). Plain data; call validate() before use
/// (the simulator and nominal_model() do).
///
///   x1(k+1) = A11 x1 + B11 u,            x(k) = C1 x1       (L1)
///   v(k)    = N(x(k), memory)                                 (backlash by default, §1.1)
///   x2(k+1) = A22 x2 + B22 v,            y    = C2 x2        (L2)
///   plus  dA X + dB u + E d + Bf f  on the state, Dd d + Df f on y.
/// Nonlinearity_: any type of nonlinearity.hpp (AnyNonlinearity for a run-time choice).
template <typename Scalar_, typename Dims_, typename Nonlinearity_ = Backlash<Scalar_>>
struct SandwichPlant {
  static_assert(is_nonlinearity<Nonlinearity_>::value, "Nonlinearity_ must meet nonlinearity.hpp's interface");
  using Scalar = Scalar_;
  using Dims = Dims_;
  using Nonlinearity = Nonlinearity_;
  static constexpr int N1 = Dims::N1, N2 = Dims::N2, N = Dims::N, NU = Dims::NU, P = Dims::P, Q = Dims::Q,
                       NF = Dims::NF, ND = Dims::ND;

  Matrix<Scalar, N1, N1> A11;
  Matrix<Scalar, N1, NU> B11;
  RowVector<Scalar, N1> C1;  ///< nonlinearity input x = C1 x1 (paper: last state of x1)
  Matrix<Scalar, N2, N2> A22;
  Vector<Scalar, N2> B22;  ///< nonlinearity output v enters L2 through B22
  Matrix<Scalar, P, N2> C2;
  typename Nonlinearity::Params nonlinearity;
  Scalar mu_l = Scalar(1);  ///< base-zone gain replacing the nonlinearity in Al (§1.4)

  Matrix<Scalar, N, N> dA;   ///< model uncertainty ΔA
  Matrix<Scalar, N, NU> dB;  ///< model uncertainty ΔB
  Matrix<Scalar, N, Q> E;    ///< disturbance input columns
  Matrix<Scalar, P, Q> Dd;   ///< disturbance feedthrough
  Matrix<Scalar, N, NF> Bf;  ///< fault input columns
  Matrix<Scalar, P, NF> Df;  ///< fault feedthrough

  Eigen::Index n1() const { return A11.rows(); }
  Eigen::Index n2() const { return A22.rows(); }
  Eigen::Index n() const { return n1() + n2(); }
  Eigen::Index nu() const { return B11.cols(); }
  Eigen::Index p() const { return C2.rows(); }
  Eigen::Index q() const { return E.cols(); }
  Eigen::Index nf() const { return Bf.cols(); }

  /// Checks every size against A11, A22, B11, C2, E and Bf, and that all entries
  /// are finite and the nonlinearity's parameters valid. Returns the first problem; never throws.
  Problem check() const noexcept {
    if (A11.rows() < 1) return Problem::empty("A11", "L1 needs at least one state");
    if (A22.rows() < 1) return Problem::empty("A22", "L2 needs at least one state");
    if (B11.cols() < 1) return Problem::empty("B11", "the plant needs at least one input");
    if (C2.rows() < 1) return Problem::empty("C2", "the plant needs at least one output");
    const auto n1_ = n1(), n2_ = n2(), n_ = n(), nu_ = nu(), p_ = p(), q_ = q(), nf_ = nf();
    using detail::matrix_problem;
    Problem e;
    if ((e = matrix_problem("A11", A11, n1_, n1_)) || (e = matrix_problem("B11", B11, n1_, nu_)) ||
        (e = matrix_problem("C1", C1, 1, n1_)) || (e = matrix_problem("A22", A22, n2_, n2_)) ||
        (e = matrix_problem("B22", B22, n2_, 1)) || (e = matrix_problem("C2", C2, p_, n2_)) ||
        (e = nonlinearity.check()) || (e = detail::scalar_problem("mu_l", mu_l)) ||
        (!(mu_l > Scalar(0)) && (e = Problem::range("mu_l", "must be > 0 (the base-zone gain of the nonlinearity)",
                                                     double(mu_l)))) ||
        (e = matrix_problem("dA", dA, n_, n_)) || (e = matrix_problem("dB", dB, n_, nu_)) ||
        (e = matrix_problem("E", E, n_, q_)) || (e = matrix_problem("Dd", Dd, p_, q_)) ||
        (e = matrix_problem("Bf", Bf, n_, nf_)) || (e = matrix_problem("Df", Df, p_, nf_)))
      return e;
    return {};
  }

  /// check(), thrown as sfd::Error naming the field.
  void validate() const { detail::raise_if(check()); }
};

/// The plant with the nonlinearity replaced by mu_l and everything else moved into
/// the generalised disturbance d* (docs/method.md §1.4). Exactly equivalent to the plant:
///   X(k+1) = Al X + B u + Bd d* + Bf f,   y = C X + Dd d* + Df f,
///   d* = [dA X + dB u ; v - mu_l x ; d]  (size n + 1 + q).
template <typename Scalar_, typename Dims_>
struct NominalModel {
  using Scalar = Scalar_;
  using Dims = Dims_;
  static constexpr int N = Dims::N, NU = Dims::NU, P = Dims::P, NF = Dims::NF, ND = Dims::ND;

  Matrix<Scalar, N, N> Al;
  Matrix<Scalar, N, NU> B;
  Matrix<Scalar, P, N> C;
  Matrix<Scalar, N, ND> Bd;  ///< Bd* = [I_n  Δ∂  E]
  Matrix<Scalar, P, ND> Dd;  ///< Dd* = [0  0  Dd]
  Matrix<Scalar, N, NF> Bf;
  Matrix<Scalar, P, NF> Df;
};

/// The base model with run-time sizes: what the compiled design library takes.
using DynamicModel = NominalModel<double, DynamicDims>;

/// The same model with run-time sizes.
template <typename Dims>
DynamicModel dynamic_model(const NominalModel<double, Dims>& m) {
  return {m.Al, m.B, m.C, m.Bd, m.Dd, m.Bf, m.Df};
}

/// Builds Al, B, C, Bd*, Dd* of docs/method.md §1.2/§1.4 from a plant. Throws sfd::Error
/// if the plant is invalid.
template <typename Scalar, typename Dims, typename Nonlinearity>
NominalModel<Scalar, Dims> nominal_model(const SandwichPlant<Scalar, Dims, Nonlinearity>& plant) {
  plant.validate();
  const auto n1 = plant.n1(), n2 = plant.n2(), n = plant.n(), nu = plant.nu(), p = plant.p(), q = plant.q();
  NominalModel<Scalar, Dims> m;
  m.Al.setZero(n, n);
  m.Al.topLeftCorner(n1, n1) = plant.A11;
  m.Al.bottomLeftCorner(n2, n1) = plant.mu_l * plant.B22 * plant.C1;
  m.Al.bottomRightCorner(n2, n2) = plant.A22;
  m.B.setZero(n, nu);
  m.B.topRows(n1) = plant.B11;
  m.C.setZero(p, n);
  m.C.rightCols(n2) = plant.C2;
  m.Bd.setZero(n, n + 1 + q);
  m.Bd.leftCols(n).setIdentity();
  m.Bd.col(n).tail(n2) = plant.B22;
  m.Bd.rightCols(q) = plant.E;
  m.Dd.setZero(p, n + 1 + q);
  m.Dd.rightCols(q) = plant.Dd;
  m.Bf = plant.Bf;
  m.Df = plant.Df;
  return m;
}

}  // namespace sfd
