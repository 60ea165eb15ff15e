#pragma once
/// \file plots.hpp
/// The figures the tools write: residuals of a run, the frequency response of a
/// design, the residual spectrum that identification used.

#include <string>
#include <vector>

#include "sfd/band.hpp"
#include "sfd/band_extremum.hpp"
#include "sfd/spectrum.hpp"
#include "sfd/state_space.hpp"
#include "sfd_app/simulation.hpp"
#include "sfd_app/svg.hpp"

namespace sfd::app {

/// Residual per observer against ±r_t, fault intervals and the transient
/// shaded, alarms marked. The y range keeps the threshold visible against a
/// large residual: at most 8 r_t (a residual beyond it is drawn at the edge).
Figure run_figure(const Config& config, const SimulationRun& run);

/// How a frequency response is drawn.
struct FrequencyPlotStyle {
  bool log_frequency = true;  ///< logarithmic frequency axis (else linear from 0)
  bool decibels = false;      ///< magnitudes in dB (else absolute, on a log axis)
};

/// What a design attained, for the frequency-response plot.
struct DesignFigures {
  BandExtremum hinf, hminus;
  double J = 0, J_star = 0, ratio = 0, spectral_radius = 0;
  bool has_bound = true;  ///< J* is a bound (one output, fault band inside the disturbance band)
};

/// ‖Gd‖_F and ‖Gf‖_F of a design's error dynamics over (0, π/T], the fault band
/// shaded and the attained H∞,F and H−,F marked.
Figure response_figure(const StateSpace<double>& gd, const StateSpace<double>& gf, double sample_time,
                       const FrequencyBand& fault_band, const DesignFigures& design, const FrequencyPlotStyle& style);

/// The amplitude spectrum of a fault-free residual with the identified peaks circled.
Figure spectrum_figure(const std::string& observer, const Spectrum& spectrum, const std::vector<SpectralPeak>& peaks,
                       const FrequencyBand& fault_band, const FrequencyPlotStyle& style);

}  // namespace sfd::app
