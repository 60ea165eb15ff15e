#pragma once
/// \file paper_example.hpp
/// The worked example of Zhou & Tan (2015), section 4, as fixed in docs/method.md §5:
/// plant, published gains (docs/method.md §4.3), conventional observer, fault profiles.

#include <cmath>

#include "observer.hpp"
#include "plant.hpp"
#include "zero_assignment.hpp"

namespace sfd::paper {

/// n1 = n2 = 2, one input, one output, q = 3 disturbances, 2 faults (actuator, sensor).
using Dims = PlantDims<2, 2, 1, 1, 3, 2>;

inline constexpr double sample_time = 0.01;  ///< T [s]
inline constexpr int samples = 2000;         ///< k = 0 … 1999
inline constexpr int transient = 200;        ///< excluded from the alarm rates

/// Plant of eq (28) with ΔA = diag(−0.05, 0, −0.05, 0), backlash m = 0.8, D = 0.05.
/// Disturbance columns: d1 at the input, d2 at the input of L2, d3 output noise.
template <typename Scalar = double, typename D = Dims>
SandwichPlant<Scalar, D> plant() {
  SandwichPlant<Scalar, D> p;
  p.A11.resize(2, 2);
  p.A11 << 0.8, 0, 0.1, 0.45;
  p.B11.resize(2, 1);
  p.B11 << 0.4, 0;
  p.C1.resize(1, 2);
  p.C1 << 0, 1;
  p.A22.resize(2, 2);
  p.A22 << 0.8, 0, 0.2, 0.9;
  p.B22.resize(2, 1);
  p.B22 << 0.25, 0;
  p.C2.resize(1, 2);
  p.C2 << 0, 1;
  p.nonlinearity = {Scalar(0.8), Scalar(0.8), Scalar(0.05), Scalar(0.05), Scalar(0)};
  p.mu_l = Scalar(1);
  p.dA.setZero(4, 4);
  p.dA.diagonal() << -0.05, 0, -0.05, 0;
  p.dB.setZero(4, 1);
  p.E.setZero(4, 3);
  p.E.col(0) << 0.4, 0, 0, 0;   // d1 enters like u: column B
  p.E.col(1) << 0, 0, 0.25, 0;  // d2 enters like v: column [0; B22]
  p.Dd.resize(1, 3);
  p.Dd << 0, 0, 1;
  p.Bf.setZero(4, 2);
  p.Bf.col(0) << 0.4, 0, 0, 0;  // actuator fault: column B
  p.Df.resize(1, 2);
  p.Df << 0, 1;                 // sensor fault
  return p;
}

/// Published gains (docs/method.md §4.3, OCR-repaired): K1 = blockdiag(R(20T), R(6T)).
template <typename Scalar = double, int N = 4, int P = 1, int M = 4>
ObserverGains<Scalar, N, P, M> gains() {
  ObserverGains<Scalar, N, P, M> g;
  g.K1 = zero_assignment_K1<Scalar>({20.0, 6.0}, sample_time);
  g.K2.resize(4, 1);
  g.K2 << 0.10126, 0.099251, -0.1199, -0.28242;
  g.K3.resize(4, 4);
  g.K3 << 0.3542, -0.0953, 0.5713, 0.4089,  //
      -0.018, 0.3131, -0.0641, 0.1239,      //
      0.5673, 0.0921, -0.1229, 0.0684,      //
      0.45169, -0.0033, -0.1192, -0.2704;
  g.K4.resize(4, 1);
  g.K4 << 0.5821, 0.05009, 0.3494, 0.6034;
  return g;
}

/// The conventional observer L = [0 0 0.1 0.1]ᵀ (m = 0).
template <typename Scalar = double, int N = 4, int P = 1, int M = 0>
ObserverGains<Scalar, N, P, M> conventional_gains() {
  Matrix<Scalar, 4, 1> L;
  L << 0, 0, 0.1, 0.1;
  return ObserverGains<Scalar, N, P, M>::conventional(L);
}

/// Input u(k) = 6 sin(6 T k).
inline double input(int k) { return 6.0 * std::sin(6.0 * sample_time * k); }

/// Known disturbances of the scenario: d1 = sin(20 T k), d2 = 0.5 sin(20 T k + 1).
/// (d3 is seeded uniform noise on [−0.01, 0.01], drawn by the caller.)
inline double d1(int k) { return std::sin(20.0 * sample_time * k); }
inline double d2(int k) { return 0.5 * std::sin(20.0 * sample_time * k + 1.0); }

/// Fault type 1 (abrupt): actuator 0.3 on 400–600, sensor −0.4 on 1200–1400.
inline double fault1_actuator(int k) { return (k >= 400 && k <= 600) ? 0.3 : 0.0; }
inline double fault1_sensor(int k) { return (k >= 1200 && k <= 1400) ? -0.4 : 0.0; }

/// Fault type 2 (incipient): trapezoids on 200–800 (actuator) and 1000–1600 (sensor).
inline double fault2_actuator(int k) {
  if (k >= 200 && k < 400) return 0.003 * (k - 200);
  if (k >= 400 && k <= 600) return 0.6;
  if (k > 600 && k < 800) return 0.6 - 0.003 * (k - 600);
  return 0.0;
}
inline double fault2_sensor(int k) {
  if (k >= 1000 && k < 1200) return -0.002 * (k - 1000);
  if (k >= 1200 && k <= 1400) return -0.4;
  if (k > 1400 && k < 1600) return -0.4 + 0.002 * (k - 1400);
  return 0.0;
}

/// Paper thresholds r_t for fault types 1 and 2.
inline constexpr double threshold_type1 = 0.025;
inline constexpr double threshold_type2 = 0.02;

}  // namespace sfd::paper
