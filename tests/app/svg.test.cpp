#include "sfd_app/svg.hpp"

#include <algorithm>

#include <catch2/catch.hpp>

#include "sfd_app/simulation.hpp"

namespace {

/// Well-formedness as an XML parser sees it: every element closed in order,
/// attributes quoted, nothing after the root. Returns "" or what is wrong.
std::string xml_problem(const std::string& doc) {
  std::vector<std::string> stack;
  std::size_t i = doc.find("<svg");
  if (doc.rfind("<?xml", 0) != 0 || i == std::string::npos) return "no XML declaration or no <svg> root";
  while ((i = doc.find('<', i)) != std::string::npos) {
    const std::size_t j = doc.find('>', i);
    if (j == std::string::npos) return "unterminated tag";
    const std::string tag = doc.substr(i + 1, j - i - 1);
    if (tag.find('<') != std::string::npos) return "'<' inside a tag";
    if (std::count(tag.begin(), tag.end(), '"') % 2) return "unbalanced quotes in <" + tag + ">";
    if (tag[0] == '/') {
      if (stack.empty() || stack.back() != tag.substr(1)) return "unexpected </" + tag.substr(1) + ">";
      stack.pop_back();
    } else if (tag.back() != '/') {
      stack.push_back(tag.substr(0, tag.find_first_of(" \n")));
    }
    i = j + 1;
    if (stack.empty()) return doc.find('<', i) == std::string::npos ? "" : "content after the root element";
  }
  return stack.empty() ? "" : "unclosed <" + stack.back() + ">";
}

}  // namespace

TEST_CASE("svg: a run's plot is well-formed and holds every series", "[app][svg]") {
  const auto c = sfd::app::load_config(std::filesystem::path(SFD_SOURCE_DIR) / "examples" / "paper.json");
  const auto run = sfd::app::simulate(c, c.scenarios[0], 1);
  const std::string svg = sfd::app::run_svg(c, run);
  CHECK(xml_problem(svg) == "");
  std::ptrdiff_t polylines = 0;
  for (std::size_t at = svg.find("<polyline"); at != std::string::npos; at = svg.find("<polyline", at + 1)) ++polylines;
  CHECK(polylines == std::ptrdiff_t(run.observers.size()));
  CHECK(svg.find("t [s]") != std::string::npos);
  CHECK(svg.find("threshold") != std::string::npos);
  CHECK(svg.find("paper: missed") != std::string::npos);
  CHECK(svg.find("conventional: missed") != std::string::npos);
  // Each residual polyline has one point per sample.
  const auto at = svg.find("points=\"");
  const auto end = svg.find('"', at + 8);
  const std::string pts = svg.substr(at + 8, end - at - 8);
  CHECK(std::count(pts.begin(), pts.end(), ',') == c.samples);
  CHECK(xml_problem("<?xml version=\"1.0\"?><svg><g></svg>") != "");  // the checker can fail
}

TEST_CASE("simulation: delays and per-fault rates of the paper run", "[app][simulation]") {
  const auto c = sfd::app::load_config(std::filesystem::path(SFD_SOURCE_DIR) / "examples" / "paper.json");
  const auto run = sfd::app::simulate(c, c.scenarios[0], 1, 5);
  for (const auto& o : run.observers) {
    REQUIRE(o.events.size() == 2);
    CHECK(o.events[0].onset == 400);
    CHECK(o.events[0].end == 600);
    CHECK(o.events[1].onset == 1200);
    CHECK(o.channel_missed.size() == 2);
    // The overall missed count is the sum over the (disjoint) channels.
    const double sum = o.channel_missed[0] * 201 + o.channel_missed[1] * 201;
    CHECK(sum == Approx(double(o.rates.missed)));
  }
}

TEST_CASE("simulation: thresholds from fault-free runs, per observer", "[app][simulation]") {
  auto c = sfd::app::load_config(std::filesystem::path(SFD_SOURCE_DIR) / "examples" / "paper.json");
  c.scenarios[0].rule = {sfd::app::ThresholdRule::Kind::FalseRate, 0.05, {11, 12}};
  const auto t = sfd::app::observer_thresholds(c, c.scenarios[0], 1);
  REQUIRE(t.size() == 2);
  CHECK(t[1] > 5 * t[0]);  // the conventional residual is much larger
  // On the calibration seeds themselves, fault-free, the false-alarm rate is at most the target.
  auto ff = c.scenarios[0];
  for (auto& f : ff.faults) f.clear();
  ff.rule = {sfd::app::ThresholdRule::Kind::Fixed, 0, {}};
  for (std::uint64_t seed : {11, 12}) {
    ff.threshold = t[0];
    const auto run = sfd::app::simulate(c, ff, seed);
    CHECK(run.observers[0].rates.false_rate() <= 0.05 + 1.0 / 1800);
  }
  c.scenarios[0].rule = {sfd::app::ThresholdRule::Kind::PeakFactor, 1.1, {11}};
  const auto peak = sfd::app::observer_thresholds(c, c.scenarios[0], 1);
  CHECK(peak[0] > t[0]);
}
