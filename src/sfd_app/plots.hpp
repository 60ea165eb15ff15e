#pragma once
/// \file plots.hpp
/// The figures the tools write: residuals of a run, the frequency response of a
/// design, the residual spectrum that identification used.

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "sfd/band.hpp"
#include "sfd/band_extremum.hpp"
#include "sfd/spectrum.hpp"
#include "sfd/state_space.hpp"
#include "sfd_app/simulation.hpp"
#include "sfd_app/svg.hpp"

namespace sfd::app {

/// A series reduced while it streams, for logs of any length: samples go
/// into at most 2 × `buckets` buckets of equal count, each keeping its
/// minimum and maximum (in order) and its first flagged x; when full,
/// neighbours merge. What a plot shows of the series is kept exactly.
class StreamingSeries {
 public:
  explicit StreamingSeries(std::size_t buckets = 1024) : buckets_(buckets) {}
  /// `counted`: y enters the peak (e.g. after the transient).
  void add(double x, double y, bool flagged, bool counted);
  /// The points (min and max of each bucket), the flagged x (one per bucket)
  /// and the largest finite |y| counted.
  void output(Series& series, std::vector<double>& flagged, double& peak) const;

 private:
  struct Bucket {
    double xmin = 0, ymin = 0, xmax = 0, ymax = 0, xflag = 0;
    bool flagged = false;
  };
  std::size_t buckets_, per_bucket_ = 1, in_last_ = 0;
  std::vector<Bucket> b_;
  double peak_ = 0;
};

/// Intervals [first, last] of x where a flag is set, for shading; at most a
/// few thousand, merging the closest when there are more.
class FaultIntervals {
 public:
  void add(double x, bool active);
  std::vector<std::pair<double, double>> intervals() const { return intervals_; }

 private:
  std::vector<std::pair<double, double>> intervals_;
  bool open_ = false;
};

/// One observer's panel of a residual plot.
struct ResidualPanel {
  ObserverEvaluation evaluation;  ///< name, r_t, rates
  Series residual;                ///< r(k) (one output) or the evaluated |r|
  std::vector<double> alarms;     ///< x of alarms after the transient
  double peak = 0;                ///< largest |residual| after the transient
};

struct ResidualPlot {
  std::string title;
  std::vector<std::pair<double, double>> faults;     ///< where any fault is active
  std::optional<std::pair<double, double>> transient;
  std::vector<std::pair<double, double>> recovery;  ///< after each fault: samples the false-alarm rate leaves out
  bool signed_residual = true;  ///< r(k) of one output against ±r_t; else |r| or its RMS against r_t
  bool rms = false;             ///< the evaluated residual is a moving RMS
  bool ground_truth = true;     ///< fault columns known (a simulation, a log with them): missed and false rates
  std::string units = "units of y";  ///< of the residual: the configuration's output_scales where it has them
  std::vector<ResidualPanel> panels;
};

/// Residual per observer against its threshold, fault intervals and the
/// transient shaded, alarms marked. The y range keeps the threshold visible
/// against a large residual: at most 8 r_t (a residual beyond it is drawn at the edge).
Figure residual_figure(const ResidualPlot& plot);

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

/// ‖Gd‖_F and ‖Gf‖_F of a design's error dynamics over (0, π/T] (T: their dt), the fault band
/// shaded and the attained H∞,F and H−,F marked.
Figure response_figure(const StateSpace<double>& gd, const StateSpace<double>& gf, const FrequencyBand& fault_band,
                       const DesignFigures& design, const FrequencyPlotStyle& style);

/// The amplitude spectrum of a fault-free residual with the identified peaks circled.
Figure spectrum_figure(const std::string& observer, const Spectrum& spectrum, const std::vector<SpectralPeak>& peaks,
                       const FrequencyBand& fault_band, const FrequencyPlotStyle& style);

}  // namespace sfd::app
