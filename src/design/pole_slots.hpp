#pragma once
// The pole-space search variables shared by the designs (private to sfd::design).

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/LU>

#include "sfd/design/nlopt_driver.hpp"
#include "sfd/error_dynamics.hpp"
#include "sfd/noise.hpp"
#include "sfd/observer_synthesis.hpp"
#include "sfd/plant.hpp"
#include "sfd/pole_zero_residual.hpp"
#include "sfd/stability.hpp"

namespace sfd::design::detail {

/// The search variables describe the n + m poles in slots of two, inside the
/// disc |λ| ≤ ρmax by construction: a slot (c, t) with c ∈ [−ρmax, ρmax] and
/// t ∈ [−1, 1] is the complex pair c ± j t √(ρmax² − c²) for t ≥ 0, or the real
/// pair c ± |t| (ρmax − |c|) for t < 0 (continuous through the double root at
/// t = 0). An odd n + m adds one real pole c. Unlike radius/angle pairs, this
/// reaches two distinct real poles, which a plant's own real modes often want.
inline Eigen::VectorXcd poles_from_parameters(const std::vector<double>& x, Eigen::Index count, double rho_max) {
  Eigen::VectorXcd p(count);
  Eigen::Index at = 0;
  std::size_t i = 0;
  for (; at + 1 < count; at += 2, i += 2) {
    const double c = x[i], t = x[i + 1];
    if (t >= 0) {
      const double w = t * std::sqrt(std::max(0.0, rho_max * rho_max - c * c));
      p(at) = {c, w};
      p(at + 1) = {c, -w};
    } else {
      const double w = -t * (rho_max - std::abs(c));
      p(at) = c + w;
      p(at + 1) = c - w;
    }
  }
  if (at < count) p(at) = x[i];
  return p;
}

/// The same poles as factors 1 + a1 q⁻¹ + a2 q⁻² of the residual filter's
/// denominator, one per slot (pole_zero_residual.hpp): a1 = −2c and
/// a2 = c² + t²(ρmax² − c²) for a complex pair, c² − t²(ρmax − |c|)² for a real one;
/// an odd count ends with 1 − c q⁻¹.
inline std::vector<Section> sections_from_parameters(const std::vector<double>& x, Eigen::Index count,
                                                     double rho_max) {
  std::vector<Section> out;
  Eigen::Index at = 0;
  for (; at + 1 < count; at += 2) {
    const double c = x[std::size_t(at)], t = x[std::size_t(at + 1)];
    const double m = rho_max - std::abs(c);
    out.push_back({-2 * c, t >= 0 ? c * c + t * t * std::max(0.0, rho_max * rho_max - c * c) : c * c - t * t * m * m});
  }
  if (at < count) out.push_back({-x[std::size_t(at)], 0});
  return out;
}

/// Adds to grad[0, count) the derivative by the slot parameters of a function
/// whose derivatives by each slot's (a1, a2) are `by_section` (the chain rule
/// through sections_from_parameters).
inline void chain_through_sections(const std::vector<double>& x, Eigen::Index count, double rho_max,
                                   const std::vector<std::array<double, 2>>& by_section, std::vector<double>& grad) {
  std::size_t slot = 0;
  Eigen::Index at = 0;
  for (; at + 1 < count; at += 2, ++slot) {
    const double c = x[std::size_t(at)], t = x[std::size_t(at + 1)], m = rho_max - std::abs(c);
    const double da2_dc = t >= 0 ? 2 * c * (1 - t * t) : 2 * c + 2 * t * t * m * (c >= 0 ? 1 : -1);
    const double da2_dt = t >= 0 ? 2 * t * std::max(0.0, rho_max * rho_max - c * c) : -2 * t * m * m;
    grad[std::size_t(at)] += -2 * by_section[slot][0] + da2_dc * by_section[slot][1];
    grad[std::size_t(at + 1)] += da2_dt * by_section[slot][1];
  }
  if (at < count) grad[std::size_t(at)] += -by_section[slot][0];
}

/// The inverse of poles_from_parameters for a conjugate-closed set inside the
/// disc: complex pairs first, then the real poles paired in sorted order.
inline std::vector<double> parameters_from_poles(const Eigen::VectorXcd& poles, double rho_max) {
  std::vector<std::complex<double>> upper;
  std::vector<double> real;
  for (Eigen::Index i = 0; i < poles.size(); ++i) {
    std::complex<double> l = poles(i);
    if (std::abs(l) > rho_max) l *= rho_max / std::abs(l);
    if (std::abs(l.imag()) <= 1e-12) real.push_back(l.real());
    else if (l.imag() > 0) upper.push_back(l);
  }
  std::sort(real.begin(), real.end());
  std::vector<double> x;
  for (const auto& l : upper) {
    const double w = std::sqrt(std::max(1e-300, rho_max * rho_max - l.real() * l.real()));
    x.push_back(l.real());
    x.push_back(std::min(1.0, l.imag() / w));
  }
  std::size_t i = 0;
  for (; i + 1 < real.size(); i += 2) {
    const double c = 0.5 * (real[i] + real[i + 1]), h = 0.5 * (real[i + 1] - real[i]);
    x.push_back(c);
    x.push_back(-std::min(1.0, h / std::max(1e-300, rho_max - std::abs(c))));
  }
  if (i < real.size()) x.push_back(real[i]);
  return x;
}

/// Starting poles. Start 0 is the notch: the plant's own poles and the
/// assigned zeros pulled inside to radius 0.9, so that R(z) is flat but for
/// notches at the assigned frequencies. Later starts pull the zeros in to a
/// seeded random radius in [0.5, 0.95] and jitter every pole.
inline std::vector<double> start_parameters(const Eigen::VectorXcd& plant_poles, const Eigen::VectorXcd& assigned,
                                            double rho_max, int start, std::uint64_t seed) {
  UniformNoise rng(seed * 1000003ull + std::uint64_t(start));
  const double pull = start == 0 ? 0.9 : 0.5 + 0.45 * rng.unit();
  Eigen::VectorXcd p(plant_poles.size() + assigned.size());
  p << plant_poles, pull * assigned;
  std::vector<double> x = parameters_from_poles(p, rho_max);
  if (start > 0)
    for (std::size_t i = 0; i < x.size(); ++i) {
      const bool spread = i % 2 == 1;  // (c, t) slots; a trailing odd entry is a real pole c
      const double lo = spread ? -1.0 : -rho_max, hi = spread ? 1.0 : rho_max;
      x[i] = std::min(hi, std::max(lo, x[i] + 0.1 * (rng.unit() - 0.5) * (hi - lo)));
    }
  return x;
}

/// Bounds and initial steps of the slots of `count` poles, appended to `prob`:
/// (c, t) ∈ [−ρmax, ρmax] × [−1, 1] with steps (step_c, step_t), and c alone
/// for an odd count.
inline void add_pole_slots(SearchProblem& prob, Eigen::Index count, double rho_max, double step_c, double step_t) {
  for (Eigen::Index k = 0; k + 1 < count; k += 2) {
    prob.lower.insert(prob.lower.end(), {-rho_max, -1.0});
    prob.upper.insert(prob.upper.end(), {rho_max, 1.0});
    prob.initial_step.insert(prob.initial_step.end(), {step_c, step_t});
  }
  if (count % 2) {
    prob.lower.push_back(-rho_max);
    prob.upper.push_back(rho_max);
    prob.initial_step.push_back(step_c);
  }
}

/// Realises gains by `place` (requested poles → gains) for poles inside ρmax;
/// nudges coincident poles apart if needed. Poles pressed against ρmax can land
/// a hair outside after placement: they are asked for again pulled in by that
/// excess, so a Placed result has ρ(Ã) ≤ ρmax exactly (else it is Inaccurate,
/// with the reason).
template <typename Place>
RealisedGains realise_by(const DynamicModel& model, const Place& place_once, Eigen::VectorXcd poles, double rho_max) {
  const auto place = [&](const Eigen::VectorXcd& request) {
    RealisedGains g = place_once(request);
    for (double nudge : {1e-6, 1e-4, 1e-3}) {
      if (g.placement.status != PlacementStatus::Inaccurate) break;
      Eigen::VectorXcd moved = request;
      for (Eigen::Index i = 0; i < request.size(); ++i) {
        // Pull each pole in by its own small factor; conjugates move together.
        const Eigen::Index slot = request(i).imag() < 0 ? i - 1 : i;
        moved(i) = request(i) * (1 - nudge * double(slot + 1));
      }
      g = place_once(moved);
    }
    return g;
  };
  RealisedGains g = place(poles);
  for (int attempt = 0; attempt < 4 && g.placement.status == PlacementStatus::Placed; ++attempt) {
    const double rho = spectral_radius(error_dynamics(model, g.gains).A);
    if (rho <= rho_max) return g;
    if (attempt == 3) {
      g.placement.status = PlacementStatus::Inaccurate;
      g.placement.message = sfd::detail::text("the realised gains put rho(A~) at ", rho, ", above rho_max = ", rho_max,
                                              " (pole placement lost accuracy)");
      return g;
    }
    poles *= (rho_max / rho) * (1 - 1e-7 * std::pow(10.0, attempt));
    g = place(poles);
  }
  return g;
}

/// Throws sfd::Error when K1 holds a frequency more often than the outputs are
/// independent (rank C): the extra copies are modes no output can see.
inline void check_notch_copies(const DynamicModel& model, int copies) {
  if (copies <= 1) return;
  const Eigen::Index rank = Eigen::FullPivLU<MatrixXd>(model.C).rank();
  if (rank < copies)
    sfd::detail::raise("notches", "every-output needs ", copies, " independent outputs, but C has rank ", rank,
                       " (the outputs are linearly dependent): give notches \"one-combination\"");
}

/// One output: K2, K4 placed for K1, K3 (gains_from_poles), inside ρmax.
inline RealisedGains realise(const DynamicModel& model, const MatrixXd& K1, const MatrixXd& K3,
                             const Eigen::VectorXcd& poles, double rho_max) {
  return realise_by(model, [&](const Eigen::VectorXcd& request) { return gains_from_poles(model, K1, K3, request); },
                    poles, rho_max);
}

/// The same for a model of several outputs: placed for one combination
/// y' = cᵀy of the outputs (c all-equal at start 0, seeded at the others), then
/// K2 = K2' cᵀ and K4 = K4' cᵀ, which give Ã the same poles. One output: realise().
///
/// One combination cannot see a mode that K1 holds more than once (an assigned
/// frequency notched in every output): there the augmented pair is first made
/// cyclic by a seeded output feedback L0 (Heymann's lemma), Ã = (A_aug − L0 C_aug)
/// − l cᵀC_aug, and l is placed for the one combination: [K4; −K2] = L0 + l cᵀ.
inline RealisedGains realise_for_outputs(const DynamicModel& model, const MatrixXd& K1, const MatrixXd& K3,
                                         const Eigen::VectorXcd& poles, double rho_max, int start,
                                         std::uint64_t seed) {
  const Eigen::Index p = model.C.rows(), n = model.Al.rows(), m = K1.rows();
  if (p == 1) return realise(model, K1, K3, poles, rho_max);
  std::mt19937_64 rng(seed * 1000003u + std::uint64_t(start));
  const auto uniform = [&rng] { return double(rng() >> 11) * 0x1.0p-52 - 1; };  // [−1, 1)
  Eigen::VectorXd c = Eigen::VectorXd::Ones(p);
  if (start > 0)
    for (Eigen::Index i = 0; i < p; ++i) c(i) = uniform();
  c.normalize();
  MatrixXd A_aug = MatrixXd::Zero(n + m, n + m);
  A_aug.topLeftCorner(n, n) = model.Al;
  A_aug.topRightCorner(n, m) = -K3;
  A_aug.bottomRightCorner(m, m) = K1;
  MatrixXd C_aug = MatrixXd::Zero(p, n + m);
  C_aug.leftCols(n) = model.C;
  const MatrixXd cC = c.transpose() * C_aug;
  if (is_observable(A_aug, cC)) {
    DynamicModel one = model;
    one.C = c.transpose() * model.C;
    one.Dd = c.transpose() * model.Dd;
    one.Df = c.transpose() * model.Df;
    RealisedGains r = realise(one, K1, K3, poles, rho_max);  // Ã's poles are one-output's: ρ holds
    if (r.placement.status == PlacementStatus::Placed) {
      r.gains.K2 = r.gains.K2 * c.transpose();
      r.gains.K4 = r.gains.K4 * c.transpose();
    }
    return r;
  }
  // L0 a twentieth of A_aug's scale seen through C_aug: it separates K1's copies, and
  // starts from it ended at a lower J on examples/two_encoder_drive.json than at 0.005 or 0.5.
  const double scale = A_aug.norm() / std::max(C_aug.norm(), std::numeric_limits<double>::min());
  RealisedGains r;
  for (int attempt = 0; attempt < 8; ++attempt) {
    MatrixXd L0(n + m, p);
    for (Eigen::Index j = 0; j < p; ++j)
      for (Eigen::Index i = 0; i < n + m; ++i) L0(i, j) = 0.05 * scale * uniform();
    const MatrixXd A0 = A_aug - L0 * C_aug;
    if (!is_observable(A0, cC)) continue;
    r = realise_by(
        model,
        [&](const Eigen::VectorXcd& request) {
          RealisedGains g;
          g.placement = place_observer_poles(A0, cC, request);
          g.gains.K1 = K1;
          g.gains.K3 = K3;
          if (g.placement.L.rows() != n + m) return g;
          const MatrixXd L = L0 + g.placement.L * c.transpose();
          g.gains.K4 = L.topRows(n);
          g.gains.K2 = -L.bottomRows(m);
          return g;
        },
        poles, rho_max);
    if (r.placement.status == PlacementStatus::Placed) return r;
  }
  if (r.placement.message.empty()) {
    r.placement.status = PlacementStatus::NotObservable;
    r.placement.message = "no output feedback made the augmented pair cyclic (K3 leaves a copy of K1 unobservable)";
  }
  return r;
}

}  // namespace sfd::design::detail
