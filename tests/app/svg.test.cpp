#include "sfd_app/svg.hpp"

#include <algorithm>
#include <cmath>
#include <regex>

#include <catch2/catch.hpp>

#include "svg_checks.hpp"

TEST_CASE("svg: the well-formedness check can fail", "[app][svg]") {
  CHECK(svg_checks::xml_problem("<?xml version=\"1.0\"?><svg><g></svg>") != "");
  CHECK(svg_checks::xml_problem("<?xml version=\"1.0\"?><svg><g a=\"1></g></svg>") != "");
  CHECK(svg_checks::xml_problem("<?xml version=\"1.0\"?><svg><g></g></svg>") == "");
}

TEST_CASE("svg: 200 000 samples make a small file that keeps every extreme", "[app][svg]") {
  sfd::app::Figure f;
  f.title = "long run";
  f.xlabel = "t [s]";
  sfd::app::Panel p;
  p.title = "residual";
  p.ylabel = "r";
  sfd::app::Series s{"r(k)", {}, {}, "#1f77b4", false};
  const int n = 200000;
  for (int k = 0; k < n; ++k) {
    s.x.push_back(0.01 * k);
    s.y.push_back(k == 123457 ? 9.0 : k == 7 ? -5.0 : std::sin(0.37 * k));
    if (k % 3 == 0) p.ticks.push_back(0.01 * k);  // an alarm at every third sample
  }
  p.series.push_back(s);
  p.hlines = {0.5, -0.5};
  f.panels.push_back(p);
  const auto r = sfd::app::render(f);
  CHECK(r.svg.size() < 200000);  // 1 MB is the target; the file is far smaller
  const auto points = svg_checks::polyline_points(r.svg);
  REQUIRE(points.size() == 1);
  CHECK(points[0].size() <= 4 * 701);
  // The spike up to 9 at k = 123457 and the dip to −5 at k = 7 survive the
  // decimation: they are the drawn extremes, and between them the sine's own
  // extremes ±1 sit where a linear axis puts them (8 and 10 units below 9).
  std::vector<double> ys;
  for (const auto& pt : points[0]) ys.push_back(pt.second);  // pixel y grows downwards
  std::sort(ys.begin(), ys.end());
  const double y9 = ys.front(), y_5 = ys.back(), per_unit = (y_5 - y9) / 14.0;
  REQUIRE(per_unit > 0);
  CHECK(ys[1] == Approx(y9 + 8 * per_unit).margin(0.5));             // sin's maximum, 1
  CHECK(ys[ys.size() - 2] == Approx(y9 + 10 * per_unit).margin(0.5));  // sin's minimum, −1
  // Alarm marks are merged into runs of pixel columns: one rectangle here.
  CHECK(svg_checks::count(r.svg, "fill=\"#d62728\"") <= 2);  // the run, and its legend swatch
}

TEST_CASE("svg: text never overlaps and stays on the canvas, log axes label their decades", "[app][svg]") {
  sfd::app::Figure f;
  f.title = "A title long enough to matter, with markers crowded at one point";
  f.xlabel = "angular frequency [rad/s]";
  f.log_x = true;
  sfd::app::Panel p;
  p.title = "J = 11.466753, J* = 11.466753, J/J* = 1.0000000; rho(A~) = 0.9835";
  p.ylabel = "Frobenius norm  (log scale)";
  p.log_y = true;
  sfd::app::Series s{"||Gd||_F", {}, {}, "#1f77b4", false};
  for (int i = 0; i <= 400; ++i) {
    const double w = 0.01 * std::pow(10.0, 4.5 * i / 400);
    s.x.push_back(w);
    s.y.push_back(1 / (0.05 + std::abs(w - 20)));
  }
  p.series.push_back(s);
  p.shadings = {{{{0, 1e-9}}, "a band far too narrow to see at this scale", "#dddddd"}};
  // Five labels at the same point: each must find a free place or go to the legend.
  for (int i = 0; i < 5; ++i) p.markers.push_back({20, 20, "marker label number " + std::to_string(i)});
  f.panels.push_back(p);
  f.panels.push_back(p);  // a second panel below: its title must not meet the first panel's x labels
  const auto r = sfd::app::render(f);
  CHECK(svg_checks::xml_problem(r.svg) == "");
  CHECK(svg_checks::overlapping_text(r) == "");
  CHECK(svg_checks::text_outside(r) == "");
  for (const char* decade : {">0.1<", ">1<", ">10<", ">100<"}) CHECK(r.svg.find(decade) != std::string::npos);
  // The narrow band is drawn at least 3 px wide.
  const std::regex band("<rect x=\"[0-9.e+-]+\" y=\"[0-9.]+\" width=\"([0-9.e+-]+)\" height=\"210\" fill=\"#dddddd\"/>");
  std::smatch m;
  REQUIRE(std::regex_search(r.svg, m, band));
  CHECK(std::stod(m[1]) >= 3);
}

TEST_CASE("svg: text boxes are never narrower than the glyphs", "[app][svg]") {
  // DejaVu Sans advances (units of the em): digits 0.636, 'm' 0.974, 'W' 0.989, space 0.318.
  CHECK(sfd::app::text_width("0123456789", 10) >= 63.6);
  CHECK(sfd::app::text_width("mmmm", 10) >= 38.9);
  CHECK(sfd::app::text_width("WWWW", 10) >= 39.5);
  CHECK(sfd::app::text_width("    ", 10) >= 12.7);
  CHECK(sfd::app::text_width("ab", 10, true) > sfd::app::text_width("ab", 10));
}
