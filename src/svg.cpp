#include "sfd_app/svg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace sfd::app {
namespace {

constexpr double left = 80, plot_width = 700, top = 50, panel_height = 210, gap = 64;
constexpr double font = 12, title_font = 16, panel_title_font = 13;
constexpr double legend_swatch = 28;  // legend text starts this far right of the panel's edge + 12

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
std::vector<double> linear_ticks(double lo, double hi) {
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

/// Ticks of a log axis over [10^lo, 10^hi]: every decade (every other one when
/// there are many), with 2 and 5 between them when the range is short.
std::vector<double> log_ticks(double lo, double hi) {
  std::vector<double> t;
  const double step = hi - lo > 10 ? 2 : 1;
  for (double e = std::ceil(lo - 1e-9); e <= hi + 1e-9; e += step) {
    t.push_back(std::pow(10.0, e));
    if (hi - lo < 2.5)
      for (double m : {2.0, 5.0})
        if (e + std::log10(m) <= hi) t.push_back(m * std::pow(10.0, e));
  }
  if (hi - lo < 2.5 && std::ceil(lo - 1e-9) > lo)  // the 2 and 5 of the decade below
    for (double m : {2.0, 5.0})
      if (std::floor(lo) + std::log10(m) >= lo) t.push_back(m * std::pow(10.0, std::floor(lo)));
  std::sort(t.begin(), t.end());
  return t;
}

struct Axis {
  double lo, hi, p0, p1;  // data range (exponents for a log axis) → pixel range
  bool log;
  double map(double v) const {
    if (log) v = std::log10(std::max(v, std::pow(10.0, lo - 3)));
    return p0 + (v - lo) / (hi - lo) * (p1 - p0);
  }
  bool drawable(double v) const { return std::isfinite(v) && (!log || v > 0); }
};

/// Writes text and remembers the box it takes.
class Canvas {
 public:
  std::ostringstream out;
  std::vector<TextBox> boxes;

  static TextBox box(double x, double y, const std::string& anchor, double size, bool bold, const std::string& s) {
    const double w = text_width(s, size, bold);
    const double x0 = anchor == "middle" ? x - w / 2 : anchor == "end" ? x - w : x;
    return {x0, y - 0.80 * size, x0 + w, y + 0.25 * size, s};
  }
  bool free(const TextBox& b) const {
    return std::none_of(boxes.begin(), boxes.end(), [&](const TextBox& o) { return b.intersects(o); });
  }
  void text(double x, double y, const std::string& anchor, double size, bool bold, const std::string& s,
            const std::string& extra = "") {
    if (s.empty()) return;
    boxes.push_back(box(x, y, anchor, size, bold, s));
    out << "<text x=\"" << num(x) << "\" y=\"" << num(y) << "\"" << (anchor == "start" ? "" : " text-anchor=\"" + anchor + "\"")
        << (size == font ? "" : " font-size=\"" + num(size) + "\"") << (bold ? " font-weight=\"bold\"" : "") << extra
        << ">" << escape(s) << "</text>\n";
  }
  /// Vertical text centred at (x, y), reading upwards.
  void vertical_text(double x, double y, const std::string& s) {
    const double w = text_width(s, font);
    boxes.push_back({x - 0.80 * font, y - w / 2, x + 0.25 * font, y + w / 2, s});
    out << "<text transform=\"translate(" << num(x) << "," << num(y) << ") rotate(-90)\" text-anchor=\"middle\">"
        << escape(s) << "</text>\n";
  }
};

/// The points of a series to draw: all of them when there are few, else per
/// pixel column the first, the lowest, the highest and the last (in sample
/// order), which keeps every peak a full-resolution plot would show.
std::vector<std::pair<double, double>> decimated(const Series& s, const Axis& X, const Axis& Y) {
  std::vector<std::pair<double, double>> pts;
  const std::size_t n = std::min(s.x.size(), s.y.size());
  pts.reserve(std::min<std::size_t>(n, 4 * std::size_t(plot_width) + 8));
  long column = std::numeric_limits<long>::min();
  std::size_t first = 0, last = 0, lowest = 0, highest = 0, count = 0;
  auto flush = [&] {
    if (count == 0) return;
    std::vector<std::size_t> idx{first, lowest, highest, last};
    std::sort(idx.begin(), idx.end());
    idx.erase(std::unique(idx.begin(), idx.end()), idx.end());
    for (std::size_t k : idx) pts.push_back({X.map(s.x[k]), Y.map(s.y[k])});
  };
  for (std::size_t k = 0; k < n; ++k) {
    if (!X.drawable(s.x[k]) || !Y.drawable(s.y[k])) continue;
    const long c = long(std::floor(X.map(s.x[k])));
    if (c != column) {
      flush();
      column = c, first = lowest = highest = k, count = 0;
    }
    ++count;
    last = k;
    if (s.y[k] < s.y[lowest]) lowest = k;
    if (s.y[k] > s.y[highest]) highest = k;
  }
  flush();
  return pts;
}

}  // namespace

double text_width(const std::string& text, double size, bool bold) {
  double em = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c >= 0x80) {  // a UTF-8 sequence counts once, as a wide glyph
      if ((c & 0xC0) == 0xC0) em += 0.80;
      continue;
    }
    if (c == ' ') em += 0.33;
    else if (std::string("il.,:;'!|").find(char(c)) != std::string::npos) em += 0.33;
    else if (std::string("fjtr()[]/-\\").find(char(c)) != std::string::npos) em += 0.45;
    else if (c == 'm' || c == 'w' || c == '%' || c == 'M' || c == 'W' || c == '@') em += 1.0;
    else if (c >= 'A' && c <= 'Z') em += 0.78;
    else if (std::string("=+~<>*#&_").find(char(c)) != std::string::npos) em += 0.86;
    else em += 0.64;  // digits and the other lower-case letters
  }
  return em * size * (bold ? 1.12 : 1.0);
}

RenderedFigure render(const Figure& f) {
  // Legend text on the right decides the right margin; the titles, the width.
  double legend_width = 60;
  for (const auto& p : f.panels) {
    for (const auto& s : p.series) legend_width = std::max(legend_width, text_width(s.label, font));
    for (const auto& l : {p.hline_label, p.ticks_label}) legend_width = std::max(legend_width, text_width(l, font));
    for (const auto& s : p.shadings) legend_width = std::max(legend_width, text_width(s.label, font));
    for (const auto& m : p.markers) legend_width = std::max(legend_width, text_width("o " + m.label, font));
  }
  const double right = 12 + legend_swatch + legend_width + 12;
  double width = left + plot_width + right;
  width = std::max(width, text_width(f.title, title_font) + 40);
  for (const auto& p : f.panels) width = std::max(width, left + text_width(p.title, panel_title_font, true) + 20);
  width = std::ceil(width);  // whole pixels: a PNG of the declared size
  const double height = top + double(f.panels.size()) * (panel_height + gap) + 10;
  const double x_end = left + plot_width;

  Canvas o;
  o.out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
        << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << num(width) << "\" height=\"" << num(height)
        << "\" viewBox=\"0 0 " << num(width) << " " << num(height) << "\" font-family=\"DejaVu Sans, sans-serif\" font-size=\""
        << num(font) << "\">\n"
        << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  o.text(width / 2, 24, "middle", title_font, false, f.title);

  // Shared x range.
  double xlo = std::numeric_limits<double>::infinity(), xhi = -xlo;
  for (const auto& p : f.panels)
    for (const auto& s : p.series)
      for (double x : s.x)
        if (std::isfinite(x) && (!f.log_x || x > 0)) xlo = std::min(xlo, x), xhi = std::max(xhi, x);
  if (!(xhi > xlo)) xlo = f.log_x ? 0.1 : 0, xhi = f.log_x ? 10 : 1;
  if (f.log_x) xlo = std::log10(xlo), xhi = std::log10(xhi);
  const Axis X{xlo, xhi, left, x_end, f.log_x};

  for (std::size_t i = 0; i < f.panels.size(); ++i) {
    const Panel& p = f.panels[i];
    const double y0 = top + double(i) * (panel_height + gap), y_end = y0 + panel_height;
    double ylo = std::numeric_limits<double>::infinity(), yhi = -ylo;
    if (p.y_range) {
      ylo = p.y_range->first, yhi = p.y_range->second;
      if (p.log_y) ylo = std::log10(ylo), yhi = std::log10(yhi);
    } else {
      auto take = [&](double y) {
        if (!std::isfinite(y) || (p.log_y && y <= 0)) return;
        ylo = std::min(ylo, y), yhi = std::max(yhi, y);
      };
      for (const auto& s : p.series)
        for (double y : s.y) take(y);
      for (double h : p.hlines) take(h);
      for (const auto& m : p.markers) take(m.y);
      if (!(yhi >= ylo)) ylo = p.log_y ? 0.1 : 0, yhi = p.log_y ? 10 : 1;
      if (p.log_y) {
        ylo = std::floor(std::log10(ylo)), yhi = std::ceil(std::log10(yhi));
        if (yhi - ylo < 1) yhi = ylo + 1;
      } else {
        const double pad = 0.05 * std::max(yhi - ylo, 1e-12 * std::max(1.0, std::abs(yhi)));
        ylo -= pad, yhi += pad;
      }
    }
    const Axis Y{ylo, yhi, y_end, y0, p.log_y};
    auto clamp_y = [&](double py) { return std::min(std::max(py, y0), y_end); };
    auto clamp_x = [&](double px) { return std::min(std::max(px, left), x_end); };

    o.out << "<g>\n";
    o.text(left, y0 - 8, "start", panel_title_font, true, p.title);
    for (const auto& s : p.shadings)
      for (const auto& iv : s.intervals) {
        // At least 3 px wide, so that a narrow band or a one-sample fault stays visible.
        double a = clamp_x(X.map(f.log_x && iv.first <= 0 ? std::pow(10.0, xlo) : iv.first));
        double b = clamp_x(X.map(iv.second));
        if (b - a < 3) a = std::max(left, std::min(a, x_end - 3)), b = a + 3;
        o.out << "<rect x=\"" << num(a) << "\" y=\"" << num(y0) << "\" width=\"" << num(b - a) << "\" height=\""
              << num(panel_height) << "\" fill=\"" << s.fill << "\"/>\n";
      }
    // Grid and tick labels; a label that would overlap its neighbour is left out.
    const auto xt = f.log_x ? log_ticks(xlo, xhi) : linear_ticks(xlo, xhi);
    for (double t : xt) {
      const double px = X.map(t);
      if (px < left - 0.5 || px > x_end + 0.5) continue;
      o.out << "<line x1=\"" << num(px) << "\" y1=\"" << num(y0) << "\" x2=\"" << num(px) << "\" y2=\"" << num(y_end)
            << "\" stroke=\"#eeeeee\"/>\n";
      if (o.free(Canvas::box(px, y_end + 16, "middle", font, false, num(t))))
        o.text(px, y_end + 16, "middle", font, false, num(t));
    }
    const auto yt = p.log_y ? log_ticks(ylo, yhi) : linear_ticks(ylo, yhi);
    for (double t : yt) {
      const double py = Y.map(t);
      if (py < y0 - 0.5 || py > y_end + 0.5) continue;
      o.out << "<line x1=\"" << num(left) << "\" y1=\"" << num(py) << "\" x2=\"" << num(x_end) << "\" y2=\"" << num(py)
            << "\" stroke=\"#eeeeee\"/>\n";
      if (o.free(Canvas::box(left - 6, py + 4, "end", font, false, num(t))))
        o.text(left - 6, py + 4, "end", font, false, num(t));
    }
    o.out << "<rect x=\"" << num(left) << "\" y=\"" << num(y0) << "\" width=\"" << num(plot_width) << "\" height=\""
          << num(panel_height) << "\" fill=\"none\" stroke=\"black\"/>\n";
    o.vertical_text(16, y0 + panel_height / 2, p.ylabel);
    for (double h : p.hlines)
      if (Y.drawable(h))
        o.out << "<line x1=\"" << num(left) << "\" y1=\"" << num(clamp_y(Y.map(h))) << "\" x2=\"" << num(x_end)
              << "\" y2=\"" << num(clamp_y(Y.map(h))) << "\" stroke=\"#d62728\" stroke-width=\"1.5\"/>\n";
    for (const auto& s : p.series) {
      o.out << "<polyline fill=\"none\" stroke=\"" << s.colour << "\" stroke-width=\"1.2\""
            << (s.dashed ? " stroke-dasharray=\"6,3\"" : "") << " points=\"";
      for (const auto& [px, py] : decimated(s, X, Y)) o.out << num(px) << "," << num(clamp_y(py)) << " ";
      o.out << "\"/>\n";
    }
    // Alarm marks as runs of pixel columns.
    std::vector<long> columns;
    for (double t : p.ticks)
      if (X.drawable(t)) columns.push_back(long(std::floor(clamp_x(X.map(t)))));
    std::sort(columns.begin(), columns.end());
    columns.erase(std::unique(columns.begin(), columns.end()), columns.end());
    for (std::size_t k = 0; k < columns.size();) {
      std::size_t j = k;
      while (j + 1 < columns.size() && columns[j + 1] == columns[j] + 1) ++j;
      o.out << "<rect x=\"" << columns[k] << "\" y=\"" << num(y_end - 7) << "\" width=\"" << (columns[j] - columns[k] + 1)
            << "\" height=\"7\" fill=\"#d62728\"/>\n";
      k = j + 1;
    }

    // Legend to the right of the panel.
    double ly = y0 + 14;
    const double lx = x_end + 12;
    auto legend = [&](const std::string& label, const std::string& swatch) {
      if (label.empty()) return;
      o.out << swatch;
      o.text(lx + legend_swatch, ly, "start", font, false, label);
      ly += 18;
    };
    for (const auto& s : p.series)
      legend(s.label, "<line x1=\"" + num(lx) + "\" y1=\"" + num(ly - 4) + "\" x2=\"" + num(lx + 22) + "\" y2=\"" +
                          num(ly - 4) + "\" stroke=\"" + s.colour + "\" stroke-width=\"2\"" +
                          (s.dashed ? " stroke-dasharray=\"6,3\"" : "") + "/>\n");
    legend(p.hline_label, "<line x1=\"" + num(lx) + "\" y1=\"" + num(ly - 4) + "\" x2=\"" + num(lx + 22) + "\" y2=\"" +
                              num(ly - 4) + "\" stroke=\"#d62728\" stroke-width=\"2\"/>\n");
    for (const auto& s : p.shadings)
      legend(s.label, "<rect x=\"" + num(lx) + "\" y=\"" + num(ly - 10) + "\" width=\"22\" height=\"10\" fill=\"" + s.fill +
                          "\"/>\n");
    legend(p.ticks_label, "<rect x=\"" + num(lx + 9) + "\" y=\"" + num(ly - 10) + "\" width=\"4\" height=\"10\" fill=\"#d62728\"/>\n");

    // Markers: the label goes beside its point where it stays inside the panel
    // and overlaps no other text; failing that, into the legend.
    for (const auto& m : p.markers) {
      if (!X.drawable(m.x) || !Y.drawable(m.y)) continue;
      const double mx = X.map(m.x), my = clamp_y(Y.map(m.y));
      o.out << "<circle cx=\"" << num(mx) << "\" cy=\"" << num(my) << "\" r=\"4\" fill=\"none\" stroke=\"black\" "
            << "stroke-width=\"1.5\"/>\n";
      bool placed = false;
      for (double dy : {-7.0, 16.0, -21.0, 30.0, -35.0, 44.0})
        for (const char* anchor : {"start", "end"}) {
          if (placed) break;
          const double tx = mx + (anchor[0] == 's' ? 7 : -7), ty = my + dy;
          const TextBox b = Canvas::box(tx, ty, anchor, font, false, m.label);
          if (b.x0 < left + 2 || b.x1 > x_end - 2 || b.y0 < y0 + 2 || b.y1 > y_end - 2 || !o.free(b)) continue;
          o.text(tx, ty, anchor, font, false, m.label);
          placed = true;
        }
      if (!placed)
        legend("o " + m.label, "");
    }
    o.text((left + x_end) / 2, y_end + 34, "middle", font, false, f.xlabel);
    o.out << "</g>\n";
  }
  o.out << "</svg>\n";
  return {o.out.str(), width, height, o.boxes};
}

std::string render_svg(const Figure& figure) { return render(figure).svg; }

}  // namespace sfd::app
