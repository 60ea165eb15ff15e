#include "sfd_app/design_setup.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <catch2/catch.hpp>

#include "../test_support.hpp"

using sfd::test::paper_json;

namespace {

bool mentions(const std::vector<std::string>& warnings, const std::string& text) {
  return std::any_of(warnings.begin(), warnings.end(), [&](const std::string& w) { return w.find(text) != w.npos; });
}

}  // namespace

TEST_CASE("design setup: identification finds the paper's disturbances and calls no peak noise",
          "[design_setup][identification]") {
  const auto c = sfd::app::load_config(paper_json);
  const auto seen = sfd::app::identify(c, "conventional", 2, {0, 1});
  REQUIRE(seen.frequencies.size() == 2);
  std::vector<double> w = seen.frequencies;
  std::sort(w.begin(), w.end());
  CHECK(w[0] == Approx(6.0).epsilon(1e-3));
  CHECK(w[1] == Approx(20.0).epsilon(1e-3));
  CHECK(mentions(seen.warnings, "is the frequency of input 'u'"));  // the test input is a 6 rad/s sine
  CHECK_FALSE(mentions(seen.warnings, "times above the median"));
}

TEST_CASE("design setup: peaks of the noise floor are identified with a warning that says so",
          "[design_setup][identification]") {
  auto c = sfd::app::load_config(paper_json);
  for (auto& d : c.disturbances)  // the 20 rad/s sines down to a trace: below the output noise
    if (d.signal.kind == sfd::app::Signal::Kind::Sine) d.signal.amplitude *= 1e-4;
  const sfd::FrequencyBand fault_band{0, 1};
  const auto seen = sfd::app::identify(c, "conventional", 8, fault_band);
  REQUIRE(seen.peaks.size() == 8);
  // The median of the spectrum outside the fault band, sorted in full.
  std::vector<double> floor;
  for (std::size_t k = 0; k < seen.spectrum.omega.size(); ++k)
    if (!fault_band.contains(seen.spectrum.omega[k])) floor.push_back(seen.spectrum.amplitude[k]);
  std::sort(floor.begin(), floor.end());
  const double median = floor[floor.size() / 2];
  int weak = 0;
  for (const auto& p : seen.peaks) {
    char omega[48];
    std::snprintf(omega, sizeof omega, "%.4f rad/s stands only", p.omega);
    CAPTURE(p.omega, p.amplitude, median);
    CHECK(mentions(seen.warnings, omega) == (p.amplitude < 10 * median));
    weak += p.amplitude < 10 * median;
  }
  CHECK(weak > 0);  // with 8 peaks asked, some are the noise's
  CHECK(weak < 8);  // the backlash's response to the 6 rad/s input stands out
}
