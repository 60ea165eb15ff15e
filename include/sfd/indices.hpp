#pragma once
/// \file indices.hpp
/// The design indices of docs/method.md §4.1 and the bound of §4.4:
///   H∞,F(Ωd) = max_{ω∈Ωd} ‖Gd‖_F,  H−,F(Ωf) = min_{ω∈Ωf} ‖Gf‖_F,  J = H∞,F / H−,F,
///   J* = max_{ω∈Ωf} ‖Gyd*‖_F / ‖Gyf‖_F  (no gains of any order beat it for p = 1).

#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>

#include "band.hpp"
#include "band_extremum.hpp"
#include "circle_poles.hpp"
#include "error_dynamics.hpp"
#include "frequency_response.hpp"
#include "level_set.hpp"
#include "stability.hpp"
#include "state_space.hpp"

namespace sfd {

/// Eigenvalues of A, computed once per system and shared by the indices.
struct Poles {
  Eigen::VectorXcd values;
  double spectral_radius = 0;

  /// The eigenvalues of A.
  explicit Poles(const MatrixXd& A) : values(eigenvalues(A)) { set_radius(); }
  /// A set of poles given as they are (a design's requested poles, say).
  static Poles of(Eigen::VectorXcd poles) {
    Poles p;
    p.values = std::move(poles);
    p.set_radius();
    return p;
  }

  /// Pole angles as critical frequencies for the band grid: λ gives
  /// ω = |arg λ|/T with resonance half-width (1 − |λ|)/T. Poles well inside
  /// the circle (|λ| < 0.5) make no peak a grid could miss.
  std::vector<CriticalFrequency> frequencies(double sample_time) const {
    std::vector<CriticalFrequency> out;
    for (Eigen::Index i = 0; i < values.size(); ++i) {
      const double r = std::abs(values(i));
      if (r < 0.5) continue;
      out.push_back({std::abs(std::arg(values(i))) / sample_time, std::max(std::abs(1 - r), 1e-9) / sample_time});
    }
    return out;
  }

 private:
  Poles() = default;
  void set_radius() {
    if (values.size() > 0) spectral_radius = values.cwiseAbs().maxCoeff();
  }
};

namespace detail {
/// The band extremum of ‖G‖_F by the sweep alone (grid + Brent): fast, for
/// search loops; a narrow peak between grid points can escape it.
inline BandExtremum frobenius_sweep(FrequencyResponse& fr, const FrequencyBand& band, int sign, const Poles& poles) {
  return band_extremum([&](double w) { return fr.frobenius_norm(w); }, band, sign,
                       poles.frequencies(fr.sample_time()), uniform_points(band, fr.sample_time()));
}

/// The sweep, then its level-set certificate (level_set.hpp).
inline BandExtremum frobenius_extremum(const StateSpace<double>& sys, const FrequencyBand& band, int sign,
                                       const Poles& poles, bool certify) {
  FrequencyResponse fr(sys);
  BandExtremum r = frobenius_sweep(fr, band, sign, poles);
  if (certify && strictly_stable(poles.spectral_radius))
    certify_extremum(r, [&](double w) { return fr.frobenius_norm(w); }, LevelSets::frobenius(sys), band, sign, sys.dt);
  return r;
}
}  // namespace detail

/// H∞,F over `band` (rad/s) of a stable system, certified (result.certified).
/// For ρ(A) ≥ 1 − circle_tolerance (on or outside the circle, stability.hpp)
/// returns +∞ with status Unstable, as the established tools do. Throws
/// sfd::Error for a bad band. `certify = false` gives the sweep alone.
inline BandExtremum hinf_f(const StateSpace<double>& sys, const FrequencyBand& band, const Poles& poles,
                           bool certify = true) {
  band.validate(sys.dt, "disturbance_band");
  if (!strictly_stable(poles.spectral_radius)) {
    BandExtremum r;
    r.value = std::numeric_limits<double>::infinity();
    r.status = ExtremumStatus::Unstable;
    return r;
  }
  return detail::frobenius_extremum(sys, band, +1, poles, certify);
}

inline BandExtremum hinf_f(const StateSpace<double>& sys, const FrequencyBand& band) {
  return hinf_f(sys, band, Poles(sys.A));
}

/// H−,F over `band` (rad/s), certified for a stable system. Computed for any
/// system; status Unstable (and not certified) when ρ(A) ≥ 1 − circle_tolerance.
inline BandExtremum hminus_f(const StateSpace<double>& sys, const FrequencyBand& band, const Poles& poles,
                             bool certify = true) {
  band.validate(sys.dt, "fault_band");
  BandExtremum r = detail::frobenius_extremum(sys, band, -1, poles, certify);
  if (!strictly_stable(poles.spectral_radius)) r.status = ExtremumStatus::Unstable;
  return r;
}

inline BandExtremum hminus_f(const StateSpace<double>& sys, const FrequencyBand& band) {
  return hminus_f(sys, band, Poles(sys.A));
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
  const StateSpace<double> gyf = plant_fault_channel(model, sample_time);
  FrequencyResponse fr(gyf);
  const auto norm = [&](double w) { return fr.frobenius_norm(w); };
  const Poles poles(gyf.A);
  const auto critical = poles.frequencies(sample_time);
  const FrequencyBand full = FrequencyBand::full(sample_time);
  // A plant pole on the circle (an integrator: a position output) makes the
  // peak infinite, or as large as rounding lets it be: then the peak is the
  // largest value of a grid kept 1 % of π/T away from such poles.
  std::vector<double> on_circle;
  for (Eigen::Index i = 0; i < poles.values.size(); ++i)
    if (std::abs(poles.values(i)) >= 1 - 1e-9) on_circle.push_back(std::abs(std::arg(poles.values(i))) / sample_time);
  double peak = 0;
  if (on_circle.empty()) {
    peak = band_extremum(norm, full, +1, critical, detail::uniform_points(full, sample_time)).value;
  } else {
    for (int i = 0; i <= 256; ++i) {
      const double w = full.high * i / 256;
      bool near = false;
      for (double c : on_circle) near = near || std::abs(w - c) < 0.01 * full.high;
      const double v = near ? 0.0 : norm(w);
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

/// Indices of the error dynamics over the two bands (docs/method.md §4.1), with the
/// eigenvalues of Ã already at hand; certified unless `certify` is false (the
/// sweep alone, for search loops whose result is certified afterwards).
inline PerformanceIndex performance_index(const ErrorDynamics<double>& e, const FrequencyBand& disturbance_band,
                                          const FrequencyBand& fault_band, double sample_time, const Poles& poles,
                                          bool certify = true) {
  PerformanceIndex p;
  p.hinf = hinf_f(disturbance_channel(e, sample_time), disturbance_band, poles, certify);
  p.hminus = hminus_f(fault_channel(e, sample_time), fault_band, poles, certify);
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
/// own transfers, certified by a level set where it is finite. At a pole of
/// the plant on the unit circle (an integrator at ω = 0) the ratio is its limit
/// there (circle_poles.hpp). It bounds J only where bound_missing() says
/// nothing. +∞ (status Infinite) where Gyf vanishes.
template <typename Dims>
BandExtremum design_limit(const NominalModel<double, Dims>& model, const FrequencyBand& fault_band, double sample_time) {
  fault_band.validate(sample_time, "fault_band");
  const PlantChannels ch = plant_channels(model, sample_time);
  FrequencyResponse gd(ch.yd), gf(ch.yf);
  auto ratio = [&](double w) {
    const double num = gd.frobenius_norm(w), den = gf.frobenius_norm(w);
    return den > 0 ? num / den : std::numeric_limits<double>::infinity();
  };
  BandExtremum r = band_extremum(ratio, fault_band, +1, Poles(ch.yd.A).frequencies(sample_time),
                                 detail::uniform_points(fault_band, sample_time));
  if (r.status == ExtremumStatus::Converged)
    certify_extremum(r, ratio, LevelSets::ratio(ch.yd, ch.yf), fault_band, +1, sample_time);
  return r;
}

/// Why J* is no lower bound on J for this design problem, or "" if it is one:
/// the bound of docs/method.md §4.4 holds for one output and Ωf ⊆ Ωd.
inline std::string bound_missing(Eigen::Index outputs, const FrequencyBand& disturbance_band,
                                 const FrequencyBand& fault_band) {
  if (outputs != 1)
    return "J* bounds J for one output only; this plant has " + std::to_string(outputs);
  if (fault_band.low < disturbance_band.low || fault_band.high > disturbance_band.high)
    return "the fault band is not inside the disturbance band, so J can fall below J*";
  return "";
}

/// J / J* where J* bounds J (`missing` from bound_missing() is empty), NaN
/// elsewhere. Certified values below the bound contradict its proof: that is
/// an internal error, thrown, never a number.
inline double bound_ratio(const PerformanceIndex& index, const BandExtremum& limit, const std::string& missing) {
  if (!missing.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double ratio = index.J / limit.value;
  if (index.hinf.certified && index.hminus.certified && limit.certified && ratio < 1 - 1e-9)
    detail::raise("internal error", "certified J/J* = ", ratio,
                  " < 1 for one output; the bound of docs/method.md §4.4 forbids it. Please report this design");
  return ratio;
}

}  // namespace sfd
