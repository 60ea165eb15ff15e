#pragma once
/// \file svg.hpp
/// Plots as SVG written directly: no runtime dependency, readable in any browser.
/// Any number of samples gives a small file: a series is reduced to its minimum
/// and maximum per pixel column, and alarm marks to runs of columns.

#include <optional>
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

/// A labelled point, e.g. an attained H∞,F or an identified peak. Its label is
/// placed beside the point where it overlaps no other text, else in the legend.
struct Marker {
  double x, y;
  std::string label;
};

/// x intervals shaded across a panel, e.g. fault intervals, the transient, a band.
struct Shading {
  std::vector<std::pair<double, double>> intervals;
  std::string label;
  std::string fill = "#dddddd";
};

struct Panel {
  std::string title;
  std::string ylabel;
  bool log_y = false;
  /// Fixed y range; data outside it is drawn at the panel's edge (clipped).
  std::optional<std::pair<double, double>> y_range;
  std::vector<Series> series;
  std::vector<Shading> shadings;
  std::vector<double> hlines;                     ///< horizontal lines, e.g. ±threshold
  std::string hline_label;
  std::vector<double> ticks;                      ///< x positions marked at the panel's foot, e.g. alarms
  std::string ticks_label;
  std::vector<Marker> markers;
};

struct Figure {
  std::string title;
  std::string xlabel;
  bool log_x = false;         ///< logarithmic x axis (only x > 0 is drawn)
  std::vector<Panel> panels;  ///< stacked, sharing the x axis
};

/// The box a text occupies in the picture [px], y downwards.
struct TextBox {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  std::string text;
  bool intersects(const TextBox& o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
};

struct RenderedFigure {
  std::string svg;              ///< the complete SVG document
  double width = 0, height = 0;  ///< its size [px]
  std::vector<TextBox> text;    ///< every text drawn, as the renderer placed it
};

/// Width [px] of a text in the plots' font (DejaVu Sans, Debian's sans-serif)
/// at `size` px: per-character advances rounded up, so a box is never too small.
double text_width(const std::string& text, double size, bool bold = false);

RenderedFigure render(const Figure& figure);

/// render(figure).svg
std::string render_svg(const Figure& figure);

}  // namespace sfd::app
