#pragma once
/// \file indices.hpp
/// The design indices of docs/method.md §4.1 and the bound of §4.4:
///   H∞,F(Ωd) = max_{ω∈Ωd} ‖Gd‖_F,  H−,F(Ωf) = min_{ω∈Ωf} ‖Gf‖_F,  J = H∞,F / H−,F,
///   J* = max_{ω∈Ωf} ‖Gyd*‖_F / ‖Gyf‖_F  (no gains of any order beat it for p = 1).

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "band.hpp"
#include "band_extremum.hpp"
#include "error_dynamics.hpp"
#include "frequency_response.hpp"
#include "stability.hpp"
#include "state_space.hpp"

namespace sfd {

/// Eigenvalues of A, computed once per system and shared by the indices.
struct Poles {
  Eigen::VectorXcd values;
  double spectral_radius = 0;

  explicit Poles(const MatrixXd& A) : values(eigenvalues(A)) {
    if (values.size() > 0) spectral_radius = values.cwiseAbs().maxCoeff();
  }

  /// Pole angles as critical frequencies for the band grid: λ gives
  /// ω = |arg λ|/T with resonance half-width (1 − |λ|)/T. Poles well inside
  /// the circle (|λ| < 0.5) make no peak a grid could miss.
  std::vector<CriticalFrequency> frequencies(double sample_time) const;
};

/// Critical frequencies of any set of poles (see Poles::frequencies).
inline std::vector<CriticalFrequency> critical_frequencies(const Eigen::VectorXcd& poles, double sample_time) {
  std::vector<CriticalFrequency> out;
  for (Eigen::Index i = 0; i < poles.size(); ++i) {
    const double r = std::abs(poles(i));
    if (r < 0.5) continue;
    out.push_back({std::abs(std::arg(poles(i))) / sample_time, std::max(std::abs(1 - r), 1e-9) / sample_time});
  }
  return out;
}

inline std::vector<CriticalFrequency> Poles::frequencies(double sample_time) const {
  return critical_frequencies(values, sample_time);
}

inline std::vector<CriticalFrequency> pole_frequencies(const MatrixXd& A, double sample_time) {
  return Poles(A).frequencies(sample_time);
}

/// H∞,F over `band` (rad/s) of a stable system. For ρ(A) ≥ 1 − circle_tolerance (on
/// or outside the circle, stability.hpp) returns +∞ with
/// status Unstable, as the established tools do. Throws sfd::Error for a bad band.
inline BandExtremum hinf_f(const StateSpace<double>& sys, const FrequencyBand& band, double sample_time,
                           const Poles& poles) {
  band.validate(sample_time, "disturbance_band");
  BandExtremum r;
  if (!strictly_stable(poles.spectral_radius)) {
    r.value = std::numeric_limits<double>::infinity();
    r.status = ExtremumStatus::Unstable;
    return r;
  }
  FrequencyResponse fr(sys, sample_time);
  return band_extremum([&](double w) { return fr.frobenius_norm(w); }, band, +1, poles.frequencies(sample_time),
                       detail::uniform_points(band, sample_time));
}

inline BandExtremum hinf_f(const StateSpace<double>& sys, const FrequencyBand& band, double sample_time) {
  return hinf_f(sys, band, sample_time, Poles(sys.A));
}

/// H−,F over `band` (rad/s). Computed for any system; status Unstable when
/// ρ(A) ≥ 1 − circle_tolerance.
inline BandExtremum hminus_f(const StateSpace<double>& sys, const FrequencyBand& band, double sample_time,
                             const Poles& poles) {
  band.validate(sample_time, "fault_band");
  FrequencyResponse fr(sys, sample_time);
  BandExtremum r =
      band_extremum([&](double w) { return fr.frobenius_norm(w); }, band, -1, poles.frequencies(sample_time),
                    detail::uniform_points(band, sample_time));
  if (!strictly_stable(poles.spectral_radius)) r.status = ExtremumStatus::Unstable;
  return r;
}

inline BandExtremum hminus_f(const StateSpace<double>& sys, const FrequencyBand& band, double sample_time) {
  return hminus_f(sys, band, sample_time, Poles(sys.A));
}

/// The frequencies [rad/s] that K1 assigns as zeros: angles of its eigenvalues
/// on the unit circle (to 1e-9).
inline std::vector<double> assigned_frequencies(const MatrixXd& K1, double sample_time) {
  std::vector<double> out;
  if (K1.rows() == 0) return out;
  const Eigen::VectorXcd lambda = eigenvalues(K1);
  for (Eigen::Index i = 0; i < lambda.size(); ++i) {
    const auto l = lambda(i);
    if (std::abs(std::abs(l) - 1) <= 1e-9 && std::arg(l) >= 0) out.push_back(std::arg(l) / sample_time);
  }
  return out;
}

/// Throws sfd::Error if the fault band holds a frequency that K1 assigns: there
/// every input, faults included, is blocked, so H−,F = 0 (docs/method.md §4.1).
inline void check_fault_band(const MatrixXd& K1, const FrequencyBand& fault_band, double sample_time) {
  for (double w : assigned_frequencies(K1, sample_time))
    if (w >= fault_band.low - 1e-12 && w <= fault_band.high + 1e-12)
      detail::raise("fault_band", "[", fault_band.low, ", ", fault_band.high, "] rad/s contains the frequency ", w,
                    " rad/s assigned by K1; faults are blocked there too, so H-,F would be 0");
}

/// ‖Gyf‖_F this far below its peak over [0, π/T] counts as a zero of the fault
/// transfer: at a true zero on the circle the band minimum finds about 1e-11 of it.
inline constexpr double fault_zero_tolerance = 1e-8;

/// Throws sfd::Error if the plant's fault transfer Gyf vanishes (to
/// fault_zero_tolerance of its peak) somewhere in the fault band. There a fault
/// never reaches y, Gf = R·Gyf vanishes for every observer, H−,F = 0, and no
/// design can detect it: J and J* would be rounding noise.
template <typename Dims>
void check_fault_reaches_output(const NominalModel<double, Dims>& model, const FrequencyBand& fault_band,
                                double sample_time) {
  fault_band.validate(sample_time, "fault_band");
  const StateSpace<double> gyf = plant_fault_channel(model);
  FrequencyResponse fr(gyf, sample_time);
  const auto norm = [&](double w) { return fr.frobenius_norm(w); };
  const auto critical = pole_frequencies(gyf.A, sample_time);
  const FrequencyBand full = FrequencyBand::full(sample_time);
  double peak = band_extremum(norm, full, +1, critical, detail::uniform_points(full, sample_time)).value;
  if (!std::isfinite(peak)) {  // a plant pole on the circle: take the largest finite value of a grid
    peak = 0;
    for (int i = 0; i <= 256; ++i) {
      const double v = norm(full.high * i / 256);
      if (std::isfinite(v)) peak = std::max(peak, v);
    }
  }
  if (peak == 0) detail::raise("faults", "no fault reaches y: Gyf = 0 at every frequency (Bf and Df give no path)");
  const BandExtremum low = band_extremum(norm, fault_band, -1, critical, detail::uniform_points(fault_band, sample_time));
  if (low.value <= fault_zero_tolerance * peak)
    detail::raise("fault_band", "the plant's fault transfer Gyf vanishes at ", low.omega, " rad/s inside [",
                  fault_band.low, ", ", fault_band.high, "] rad/s (||Gyf||_F = ", low.value, ", peak ", peak,
                  "): a fault at that frequency never reaches y and no observer can detect it");
}

/// H∞,F, H−,F and J = H∞,F / H−,F of one design.
struct PerformanceIndex {
  BandExtremum hinf;
  BandExtremum hminus;
  double J = 0;
};

/// Indices of the error dynamics over the two bands (docs/method.md §4.1), with the
/// eigenvalues of Ã already at hand.
inline PerformanceIndex performance_index(const ErrorDynamics<double>& e, const FrequencyBand& disturbance_band,
                                          const FrequencyBand& fault_band, double sample_time, const Poles& poles) {
  PerformanceIndex p;
  p.hinf = hinf_f(disturbance_channel(e), disturbance_band, sample_time, poles);
  p.hminus = hminus_f(fault_channel(e), fault_band, sample_time, poles);
  p.J = p.hminus.value > 0 ? p.hinf.value / p.hminus.value : std::numeric_limits<double>::infinity();
  return p;
}

/// Indices of the error dynamics over the two bands (docs/method.md §4.1).
inline PerformanceIndex performance_index(const ErrorDynamics<double>& e, const FrequencyBand& disturbance_band,
                                          const FrequencyBand& fault_band, double sample_time) {
  return performance_index(e, disturbance_band, fault_band, sample_time, Poles(e.A));
}

/// Indices of a design given by plant model and gains; first checks that no
/// assigned frequency lies in the fault band (throws sfd::Error).
template <typename Dims, int N, int P, int M>
PerformanceIndex performance_index(const NominalModel<double, Dims>& model, const ObserverGains<double, N, P, M>& g,
                                   const FrequencyBand& disturbance_band, const FrequencyBand& fault_band,
                                   double sample_time) {
  fault_band.validate(sample_time, "fault_band");
  check_fault_band(g.K1, fault_band, sample_time);
  return performance_index(error_dynamics(model, g), disturbance_band, fault_band, sample_time);
}

/// J* of docs/method.md §4.4: max over the fault band of ‖Gyd*‖_F / ‖Gyf‖_F, the plant's
/// own transfers. For one output no observer of this family has J < J* when
/// Ωf ⊆ Ωd. +∞ (status Infinite) where Gyf vanishes.
template <typename Dims>
BandExtremum design_limit(const NominalModel<double, Dims>& model, const FrequencyBand& fault_band, double sample_time) {
  fault_band.validate(sample_time, "fault_band");
  FrequencyResponse gd(plant_disturbance_channel(model), sample_time);
  FrequencyResponse gf(plant_fault_channel(model), sample_time);
  MatrixXd Al = model.Al;
  auto ratio = [&](double w) {
    const double num = gd.frobenius_norm(w), den = gf.frobenius_norm(w);
    return den > 0 ? num / den : std::numeric_limits<double>::infinity();
  };
  return band_extremum(ratio, fault_band, +1, pole_frequencies(Al, sample_time),
                       detail::uniform_points(fault_band, sample_time));
}

}  // namespace sfd
