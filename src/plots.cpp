#include "sfd_app/plots.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "sfd/frequency_response.hpp"

namespace sfd::app {

void StreamingSeries::add(double x, double y, bool flagged, bool counted) {
  if (counted && std::isfinite(y)) peak_ = std::max(peak_, std::abs(y));
  if (b_.empty() || in_last_ == per_bucket_) {
    if (b_.size() == 2 * buckets_) {  // full: merge neighbours, twice the samples per bucket
      for (std::size_t i = 0; i < buckets_; ++i) {
        const Bucket &l = b_[2 * i], &r = b_[2 * i + 1];
        Bucket m = l;
        if (r.ymin < m.ymin) m.ymin = r.ymin, m.xmin = r.xmin;
        if (r.ymax > m.ymax) m.ymax = r.ymax, m.xmax = r.xmax;
        if (!m.flagged && r.flagged) m.flagged = true, m.xflag = r.xflag;
        b_[i] = m;
      }
      b_.resize(buckets_);
      per_bucket_ *= 2;
    }
    b_.push_back({x, y, x, y, x, flagged});
    in_last_ = 1;
    return;
  }
  Bucket& last = b_.back();
  if (y < last.ymin) last.ymin = y, last.xmin = x;
  if (y > last.ymax) last.ymax = y, last.xmax = x;
  if (!last.flagged && flagged) last.flagged = true, last.xflag = x;
  ++in_last_;
}

void StreamingSeries::output(Series& series, std::vector<double>& flagged, double& peak) const {
  series.x.clear();
  series.y.clear();
  for (const Bucket& b : b_) {
    const bool min_first = b.xmin <= b.xmax;
    series.x.push_back(min_first ? b.xmin : b.xmax);
    series.y.push_back(min_first ? b.ymin : b.ymax);
    if (b.xmin != b.xmax) {
      series.x.push_back(min_first ? b.xmax : b.xmin);
      series.y.push_back(min_first ? b.ymax : b.ymin);
    }
    if (b.flagged) flagged.push_back(b.xflag);
  }
  peak = peak_;
}

void FaultIntervals::add(double x, bool active) {
  if (active && open_) {
    intervals_.back().second = x;
  } else if (active) {
    intervals_.push_back({x, x});
    open_ = true;
  } else {
    open_ = false;
  }
  if (intervals_.size() > 4096 && !open_) {  // too many to draw: close the smallest gaps
    std::vector<std::pair<double, double>> merged{intervals_.front()};
    const double span = intervals_.back().second - intervals_.front().first, gap = span / 2048;
    for (std::size_t i = 1; i < intervals_.size(); ++i)
      if (intervals_[i].first - merged.back().second <= gap) merged.back().second = intervals_[i].second;
      else merged.push_back(intervals_[i]);
    intervals_ = std::move(merged);
  }
}

Figure residual_figure(const ResidualPlot& plot) {
  Figure fig;
  fig.title = plot.title;
  fig.xlabel = "t [s]";
  const Shading faults{plot.faults, "fault active", "#fdd0a2"};
  Shading settling{{}, "transient (not counted)", "#e4e4e4"};
  if (plot.transient) settling.intervals.push_back(*plot.transient);
  const Shading recovering{plot.recovery, "recovery (not counted)", "#eadcf2"};
  static const char* colours[] = {"#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2"};
  const std::string kind = plot.signed_residual ? "r(k)" : plot.rms ? "RMS of |r|" : "|r(k)|";
  for (std::size_t i = 0; i < plot.panels.size(); ++i) {
    const auto& panel = plot.panels[i];
    const auto& o = panel.evaluation;
    Panel p;
    Series s = panel.residual;
    s.label = kind;
    s.colour = colours[i % 6];
    // Keep ±r_t in sight: the range covers the residual up to 8 r_t.
    const double shown = std::max(std::min(panel.peak, 8 * o.threshold), 1.5 * o.threshold);
    if (shown > 0) p.y_range = {plot.signed_residual ? -1.05 * shown : 0.0, 1.05 * shown};
    // A rate without samples to count is "-", never nan; without ground truth
    // there are no missed or false alarms, only alarms.
    auto rate = [](const char* what, double r) {
      char b[48];
      if (std::isnan(r)) std::snprintf(b, sizeof b, "%s -", what);
      else std::snprintf(b, sizeof b, "%s %.1f %%", what, 100 * r);
      return std::string(b);
    };
    std::string figures;
    if (plot.ground_truth) {
      figures = rate("missed", o.rates.missed_rate()) + ", " + rate("false", o.rates.false_rate());
    } else {
      const auto& e = o.alarm_events;
      figures = rate("alarms", e.evaluated ? double(e.alarm_samples) / double(e.evaluated) : std::nan("")) + ", " +
                std::to_string(e.confirmed_events) + " confirmed event(s)";
    }
    char title[300];
    std::snprintf(title, sizeof title, "%s: %s (r_t = %.4g)%s", o.name.c_str(), figures.c_str(), o.threshold,
                  panel.peak > 1.05 * shown ? "; clipped at 8 r_t" : "");
    p.title = title;
    p.ylabel = kind + "  [" + plot.units + "]";
    p.series.push_back(std::move(s));
    p.hlines = plot.signed_residual ? std::vector<double>{o.threshold, -o.threshold} : std::vector<double>{o.threshold};
    p.hline_label = plot.signed_residual ? "+/- threshold" : "threshold";
    for (const Shading* shading : std::initializer_list<const Shading*>{&settling, &faults, &recovering})  // a legend names only what is drawn
      if (!shading->intervals.empty()) p.shadings.push_back(*shading);
    p.ticks = panel.alarms;
    p.ticks_label = "alarm";
    fig.panels.push_back(std::move(p));
  }
  return fig;
}

namespace {

/// Frequencies to draw over (0, π/T]: log-spaced from four decades below π/T
/// (or linear from 0), plus the given points.
std::vector<double> frequency_grid(double sample_time, const FrequencyPlotStyle& style, std::vector<double> extra) {
  const double nyquist = pi / sample_time, low = nyquist * 1e-4;
  std::vector<double> w;
  constexpr int points = 2000;
  for (int i = 0; i <= points; ++i)
    w.push_back(style.log_frequency ? low * std::pow(nyquist / low, double(i) / points) : nyquist * i / points);
  for (double x : extra)
    if (x > (style.log_frequency ? low : 0) && x < nyquist) w.push_back(x);
  std::sort(w.begin(), w.end());
  return w;
}

std::string magnitude_label(const FrequencyPlotStyle& style, const char* what) {
  return std::string(what) + (style.decibels ? "  [dB]" : "  (log scale)");
}

/// A marker's x on the axis drawn: ω = 0 sits at the left end of a log axis.
double marker_x(double omega, double sample_time, const FrequencyPlotStyle& style) {
  return style.log_frequency ? std::max(omega, pi / sample_time * 1e-4) : omega;
}

/// An extremum at ω = 0 is certified a rounding away from it (1e-10 rad/s, say): below a
/// millionth of π/T, invisible on either axis, the label says 0.
double labelled_frequency(double omega, double sample_time) {
  return std::abs(omega) < 1e-6 * pi / sample_time ? 0.0 : omega;
}

}  // namespace

Figure response_figure(const StateSpace<double>& gd_sys, const StateSpace<double>& gf_sys,
                       const FrequencyBand& fault_band, const DesignFigures& d, const FrequencyPlotStyle& style) {
  const double T = gd_sys.dt;
  FrequencyResponse gd(gd_sys), gf(gf_sys);
  Series sd{"||Gd||_F (disturbance)", {}, {}, "#1f77b4", false}, sf{"||Gf||_F (fault)", {}, {}, "#2ca02c", true};
  double peak = 0;
  for (double w : frequency_grid(T, style, {d.hinf.omega, d.hminus.omega, fault_band.low, fault_band.high})) {
    sd.x.push_back(w);
    sf.x.push_back(w);
    sd.y.push_back(gd.frobenius_norm(w));
    sf.y.push_back(gf.frobenius_norm(w));
    peak = std::max({peak, sd.y.back(), sf.y.back()});
  }
  // The assigned zeros would stretch the axis over many decades: floor at 1e-6 of the peak (−120 dB).
  auto magnitude = [&](double v) {
    v = std::max(v, 1e-6 * peak);
    return style.decibels ? 20 * std::log10(v) : v;
  };
  for (auto* s : {&sd, &sf})
    for (double& v : s->y) v = magnitude(v);
  Figure f;
  f.title = "Frequency response of the observer's error dynamics";
  f.xlabel = "angular frequency [rad/s]";
  f.log_x = style.log_frequency;
  Panel p;
  char title[200];
  if (d.has_bound)
    std::snprintf(title, sizeof title, "J = %.6g, J* = %.6g, J/J* = %.7f; rho(A~) = %.4f", d.J, d.J_star, d.ratio,
                  d.spectral_radius);
  else
    std::snprintf(title, sizeof title, "J = %.6g (no bound J* here); rho(A~) = %.4f", d.J, d.spectral_radius);
  p.title = title;
  p.ylabel = magnitude_label(style, "Frobenius norm");
  p.log_y = !style.decibels;
  p.series = {sd, sf};
  p.shadings = {{{{fault_band.low, fault_band.high}}, "fault band", "#dddddd"}};
  char a[96], b[96];
  std::snprintf(a, sizeof a, "H-inf,F %.4g at %.4g rad/s", d.hinf.value, labelled_frequency(d.hinf.omega, T));
  std::snprintf(b, sizeof b, "H-,F %.4g at %.4g rad/s", d.hminus.value, labelled_frequency(d.hminus.omega, T));
  p.markers = {{marker_x(d.hinf.omega, T, style), magnitude(d.hinf.value), a},
               {marker_x(d.hminus.omega, T, style), magnitude(d.hminus.value), b}};
  f.panels.push_back(p);
  return f;
}

Figure spectrum_figure(const std::string& observer, const Spectrum& spectrum, const std::vector<SpectralPeak>& peaks,
                       const FrequencyBand& fault_band, const FrequencyPlotStyle& style) {
  Figure f;
  f.title = "Amplitude spectrum of the fault-free residual of '" + observer + "' (Hann window)";
  f.xlabel = "angular frequency [rad/s]";
  f.log_x = style.log_frequency;
  Panel p;
  p.title = "identified peaks are circled";
  p.ylabel = style.decibels ? "amplitude  [dB re 1 unit of y]" : "amplitude  [units of y]";
  Series s{"residual spectrum", {}, {}, "#1f77b4", false};
  auto level = [&](double v) { return style.decibels ? 20 * std::log10(std::max(v, 1e-12)) : v; };
  for (std::size_t k = 0; k < spectrum.omega.size(); ++k) {  // up to π/T: nothing above a peak is hidden
    s.x.push_back(spectrum.omega[k]);
    s.y.push_back(level(spectrum.amplitude[k]));
  }
  p.series.push_back(s);
  p.shadings = {{{{fault_band.low, fault_band.high}}, "fault band (excluded)", "#dddddd"}};
  for (const auto& pk : peaks) {
    char label[48];
    std::snprintf(label, sizeof label, "%.4g rad/s", pk.omega);
    p.markers.push_back({pk.omega, level(pk.amplitude), label});
  }
  f.panels.push_back(p);
  return f;
}

}  // namespace sfd::app
