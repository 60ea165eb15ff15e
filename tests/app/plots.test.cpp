#include "sfd_app/plots.hpp"

#include <catch2/catch.hpp>

#include "../test_support.hpp"

#include "sfd/error_dynamics.hpp"
#include "sfd/indices.hpp"
#include "sfd/spectrum.hpp"
#include "svg_checks.hpp"

namespace {

using sfd::test::paper_json;

void check_readable(const sfd::app::Figure& f) {
  const auto r = sfd::app::render(f);
  CHECK(svg_checks::xml_problem(r.svg) == "");
  CHECK(svg_checks::overlapping_text(r) == "");
  CHECK(svg_checks::text_outside(r) == "");
}

}  // namespace

TEST_CASE("plots: a run's residuals, one panel per observer, thresholds in sight", "[app][plots]") {
  const auto c = sfd::app::load_config(paper_json);
  const auto run = sfd::app::simulate_to_file(c, c.scenarios[0], 1, 5, sfd::test::scratch("sfd_plot_run.csv"), false);
  const auto& f = run.plot;
  check_readable(f);
  REQUIRE(f.panels.size() == run.observers.size());
  for (std::size_t i = 0; i < f.panels.size(); ++i) {
    const auto& p = f.panels[i];
    CAPTURE(p.title);
    CHECK(p.series.size() == 1);
    CHECK(p.series[0].y.size() >= 1000);  // min and max of each pixel-sized bucket
    CHECK(p.series[0].y.size() <= std::size_t(c.samples));
    // ±r_t takes at least 1/8.4 of the half range, however large the residual.
    REQUIRE(p.y_range);
    CHECK(p.y_range->second <= 8.4 * run.observers[i].threshold + 1e-12);
    CHECK(p.y_range->second >= 1.5 * run.observers[i].threshold);
    REQUIRE(p.shadings.size() == 2);
    CHECK(p.shadings[0].intervals.size() == 1);  // the transient
    CHECK(p.shadings[1].intervals.size() == 2);  // two fault events
  }
  // The conventional residual is far above its threshold: clipped, and said so.
  CHECK(f.panels[1].title.find("clipped") != std::string::npos);
  const auto svg = sfd::app::render_svg(f);
  CHECK(svg_checks::polyline_points(svg).size() == run.observers.size());
}

TEST_CASE("plots: 200 000 samples stay under 1 MB", "[app][plots]") {
  auto c = sfd::app::load_config(paper_json);
  c.samples = 200000;
  c.scenarios.resize(1);
  const auto run = sfd::app::simulate_to_file(c, c.scenarios[0], 1, 5, sfd::test::scratch("sfd_plot_long.csv"), false);
  const auto svg = sfd::app::render_svg(run.plot);
  CHECK(svg.size() < 1000000);
  for (const auto& pts : svg_checks::polyline_points(svg)) CHECK(pts.size() <= 4 * 701);
}

TEST_CASE("plots: frequency response and spectrum, log or linear, abs or dB", "[app][plots]") {
  const auto c = sfd::app::load_config(paper_json);
  const auto model = sfd::nominal_model(c.plant);
  const auto e = sfd::error_dynamics(model, c.observers[0].gains);
  const double T = c.sample_time;
  const sfd::FrequencyBand fault{0, 1};
  const auto index = sfd::performance_index(e, sfd::FrequencyBand::full(T), fault, T);
  const sfd::app::DesignFigures d{index.hinf, index.hminus, index.J, 0, 0, 0.9855, false};
  std::vector<double> residual(1800);
  for (int k = 0; k < 1800; ++k) residual[std::size_t(k)] = std::sin(0.06 * k) + 0.3 * std::sin(0.2 * k);
  const auto spectrum = sfd::amplitude_spectrum(residual, T);
  const auto peaks = sfd::dominant_frequencies(residual, T, 2, fault);
  for (bool log_frequency : {true, false})
    for (bool decibels : {false, true}) {
      CAPTURE(log_frequency, decibels);
      const sfd::app::FrequencyPlotStyle style{log_frequency, decibels};
      const auto f = sfd::app::response_figure(sfd::disturbance_channel(e, T), sfd::fault_channel(e, T), fault, d, style);
      check_readable(f);
      CHECK(f.log_x == log_frequency);
      CHECK(f.panels[0].log_y == !decibels);
      CHECK(f.panels[0].title.find("no bound") != std::string::npos);
      // The H∞,F marker sits on the curve: at its frequency the plotted magnitude is the index.
      const auto& m = f.panels[0].markers[0];
      CHECK(m.y == Approx(decibels ? 20 * std::log10(index.hinf.value) : index.hinf.value).epsilon(1e-12));
      check_readable(sfd::app::spectrum_figure("conventional", spectrum, peaks, fault, style));
    }
  // An extremum certified a rounding away from ω = 0 is labelled 0, as the report prints it;
  // one inside the band keeps its frequency.
  auto at_zero = d;
  at_zero.hinf.omega = 5.5;
  at_zero.hminus.omega = 1.411e-10;
  const auto f = sfd::app::response_figure(sfd::disturbance_channel(e, T), sfd::fault_channel(e, T), fault, at_zero,
                                           sfd::app::FrequencyPlotStyle{true, false});
  CHECK(f.panels[0].markers[0].label.find("at 5.5 rad/s") != std::string::npos);
  CHECK(f.panels[0].markers[1].label.find("at 0 rad/s") != std::string::npos);
}
