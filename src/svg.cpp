#include "sfd_app/svg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace sfd::app {
namespace {

constexpr double width = 960, left = 80, right = 190, top = 50, panel_height = 210, gap = 60;

std::string escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

/// Ticks at 1, 2, 5 × 10^k covering [lo, hi].
std::vector<double> nice_ticks(double lo, double hi) {
  const double span = hi - lo;
  const double raw = span / 6;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (raw <= m * mag) {
      step = m * mag;
      break;
    }
  std::vector<double> t;
  for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * span; v += step) t.push_back(std::abs(v) < 1e-12 * step ? 0 : v);
  return t;
}

struct Axis {
  double lo, hi, p0, p1;  // data range → pixel range
  bool log;
  double map(double v) const {
    if (log) v = std::log10(std::max(v, std::pow(10.0, lo)));
    return p0 + (v - lo) / (hi - lo) * (p1 - p0);
  }
};

}  // namespace

std::string render_svg(const Figure& f) {
  const double height = top + double(f.panels.size()) * (panel_height + gap) + 10;
  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << num(width) << "\" height=\"" << num(height)
    << "\" viewBox=\"0 0 " << num(width) << " " << num(height) << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << num(width / 2) << "\" y=\"24\" text-anchor=\"middle\" font-size=\"16\">" << escape(f.title)
    << "</text>\n";
  // Shared x range.
  double xlo = std::numeric_limits<double>::infinity(), xhi = -xlo;
  for (const auto& p : f.panels)
    for (const auto& s : p.series)
      for (double x : s.x) xlo = std::min(xlo, x), xhi = std::max(xhi, x);
  if (!(xhi > xlo)) xlo = 0, xhi = 1;
  for (std::size_t i = 0; i < f.panels.size(); ++i) {
    const Panel& p = f.panels[i];
    const double y0 = top + double(i) * (panel_height + gap);
    double ylo = std::numeric_limits<double>::infinity(), yhi = -ylo;
    auto take = [&](double y) {
      if (!std::isfinite(y) || (p.log_y && y <= 0)) return;
      ylo = std::min(ylo, y), yhi = std::max(yhi, y);
    };
    for (const auto& s : p.series)
      for (double y : s.y) take(y);
    for (double h : p.hlines) take(h);
    for (const auto& m : p.markers) take(m.y);
    if (!(yhi >= ylo)) ylo = 0, yhi = 1;
    if (p.log_y) {
      ylo = std::floor(std::log10(ylo)), yhi = std::ceil(std::log10(yhi));
      if (yhi - ylo < 1) yhi = ylo + 1;
    } else {
      const double pad = 0.05 * std::max(yhi - ylo, 1e-12);
      ylo -= pad, yhi += pad;
    }
    const Axis X{xlo, xhi, left, width - right, false};
    const Axis Y{ylo, yhi, y0 + panel_height, y0, p.log_y};
    o << "<g>\n<text x=\"" << num(left) << "\" y=\"" << num(y0 - 8) << "\" font-size=\"13\" font-weight=\"bold\">"
      << escape(p.title) << "</text>\n";
    for (const auto& s : p.shaded)
      o << "<rect x=\"" << num(X.map(std::max(s.first, xlo))) << "\" y=\"" << num(y0) << "\" width=\""
        << num(std::max(1.0, X.map(std::min(s.second, xhi)) - X.map(std::max(s.first, xlo)))) << "\" height=\""
        << num(panel_height) << "\" fill=\"#dddddd\"/>\n";
    // Grid and ticks.
    for (double t : nice_ticks(xlo, xhi))
      o << "<line x1=\"" << num(X.map(t)) << "\" y1=\"" << num(y0) << "\" x2=\"" << num(X.map(t)) << "\" y2=\""
        << num(y0 + panel_height) << "\" stroke=\"#eeeeee\"/>\n<text x=\"" << num(X.map(t)) << "\" y=\""
        << num(y0 + panel_height + 16) << "\" text-anchor=\"middle\">" << num(t) << "</text>\n";
    std::vector<double> yt;
    if (p.log_y)
      for (double e = ylo; e <= yhi; e += 1) yt.push_back(std::pow(10.0, e));
    else
      yt = nice_ticks(ylo, yhi);
    for (double t : yt)
      o << "<line x1=\"" << num(left) << "\" y1=\"" << num(Y.map(t)) << "\" x2=\"" << num(width - right) << "\" y2=\""
        << num(Y.map(t)) << "\" stroke=\"#eeeeee\"/>\n<text x=\"" << num(left - 6) << "\" y=\"" << num(Y.map(t) + 4)
        << "\" text-anchor=\"end\">" << num(t) << "</text>\n";
    o << "<rect x=\"" << num(left) << "\" y=\"" << num(y0) << "\" width=\"" << num(width - left - right)
      << "\" height=\"" << num(panel_height) << "\" fill=\"none\" stroke=\"black\"/>\n";
    o << "<text transform=\"translate(" << num(22) << "," << num(y0 + panel_height / 2)
      << ") rotate(-90)\" text-anchor=\"middle\">" << escape(p.ylabel) << "</text>\n";
    for (double h : p.hlines)
      o << "<line x1=\"" << num(left) << "\" y1=\"" << num(Y.map(h)) << "\" x2=\"" << num(width - right) << "\" y2=\""
        << num(Y.map(h)) << "\" stroke=\"#d62728\" stroke-width=\"1.2\"/>\n";
    for (const auto& s : p.series) {
      o << "<polyline fill=\"none\" stroke=\"" << s.colour << "\" stroke-width=\"1.2\""
        << (s.dashed ? " stroke-dasharray=\"6,3\"" : "") << " points=\"";
      for (std::size_t k = 0; k < s.x.size() && k < s.y.size(); ++k) {
        if (!std::isfinite(s.y[k]) || (p.log_y && s.y[k] <= 0)) continue;
        o << num(X.map(s.x[k])) << "," << num(std::min(std::max(Y.map(s.y[k]), y0), y0 + panel_height)) << " ";
      }
      o << "\"/>\n";
    }
    for (double t : p.ticks)
      o << "<line x1=\"" << num(X.map(t)) << "\" y1=\"" << num(y0 + panel_height - 7) << "\" x2=\"" << num(X.map(t))
        << "\" y2=\"" << num(y0 + panel_height) << "\" stroke=\"#d62728\"/>\n";
    for (const auto& m : p.markers)
      o << "<circle cx=\"" << num(X.map(m.x)) << "\" cy=\"" << num(Y.map(m.y)) << "\" r=\"4\" fill=\"none\" "
        << "stroke=\"black\" stroke-width=\"1.5\"/>\n<text x=\"" << num(X.map(m.x) + 6) << "\" y=\""
        << num(Y.map(m.y) - 6) << "\">" << escape(m.label) << "</text>\n";
    // Legend to the right of the panel.
    double ly = y0 + 14;
    const double lx = width - right + 12;
    for (const auto& s : p.series) {
      o << "<line x1=\"" << num(lx) << "\" y1=\"" << num(ly - 4) << "\" x2=\"" << num(lx + 22) << "\" y2=\""
        << num(ly - 4) << "\" stroke=\"" << s.colour << "\" stroke-width=\"2\""
        << (s.dashed ? " stroke-dasharray=\"6,3\"" : "") << "/>\n<text x=\"" << num(lx + 28) << "\" y=\"" << num(ly)
        << "\">" << escape(s.label) << "</text>\n";
      ly += 18;
    }
    auto legend = [&](const std::string& label, const std::string& swatch) {
      if (label.empty()) return;
      o << swatch << "<text x=\"" << num(lx + 28) << "\" y=\"" << num(ly) << "\">" << escape(label) << "</text>\n";
      ly += 18;
    };
    legend(p.hline_label, "<line x1=\"" + num(lx) + "\" y1=\"" + num(ly - 4) + "\" x2=\"" + num(lx + 22) + "\" y2=\"" +
                              num(ly - 4) + "\" stroke=\"#d62728\" stroke-width=\"2\"/>\n");
    legend(p.shaded_label, "<rect x=\"" + num(lx) + "\" y=\"" + num(ly - 10) + "\" width=\"22\" height=\"10\" fill=\"#dddddd\"/>\n");
    legend(p.ticks_label, "<line x1=\"" + num(lx + 11) + "\" y1=\"" + num(ly - 10) + "\" x2=\"" + num(lx + 11) +
                              "\" y2=\"" + num(ly) + "\" stroke=\"#d62728\" stroke-width=\"2\"/>\n");
    o << "<text x=\"" << num((left + width - right) / 2) << "\" y=\"" << num(y0 + panel_height + 34)
      << "\" text-anchor=\"middle\">" << escape(f.xlabel) << "</text>\n</g>\n";
  }
  o << "</svg>\n";
  return o.str();
}

}  // namespace sfd::app
