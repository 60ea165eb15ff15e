#pragma once
/// \file svg.hpp
/// Plots as SVG written directly: no runtime dependency, readable in any browser.

#include <string>
#include <utility>
#include <vector>

namespace sfd::app {

struct Series {
  std::string label;
  std::vector<double> x, y;
  std::string colour = "#1f77b4";
  bool dashed = false;
};

/// A labelled point, e.g. an attained H∞,F or an identified peak.
struct Marker {
  double x, y;
  std::string label;
};

struct Panel {
  std::string title;
  std::string ylabel;
  bool log_y = false;
  std::vector<Series> series;
  std::vector<std::pair<double, double>> shaded;  ///< x intervals, e.g. fault intervals or bands
  std::string shaded_label;
  std::vector<double> hlines;                     ///< horizontal lines, e.g. ±threshold
  std::string hline_label;
  std::vector<double> ticks;                      ///< x positions marked at the panel's foot, e.g. alarms
  std::string ticks_label;
  std::vector<Marker> markers;
};

struct Figure {
  std::string title;
  std::string xlabel;
  std::vector<Panel> panels;  ///< stacked, sharing the x axis
};

/// The figure as a complete SVG document.
std::string render_svg(const Figure& figure);

}  // namespace sfd::app
