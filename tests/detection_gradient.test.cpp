// The detection objective's gradient with respect to the residual filter's
// coefficients, against central differences of the objective itself.
#include <array>

#include <catch2/catch.hpp>

#include "sfd/detection_objective.hpp"
#include "sfd/paper_example.hpp"
#include "test_support.hpp"

using sfd::Section;
using sfd::test::paper_record;

namespace {

using Gradient = std::vector<std::array<double, 2>>;

/// The objective at the factors, with the noise held at `noise`.
double at(const sfd::DetectionObjective& o, const std::vector<Section>& zeros, const std::vector<Section>& poles,
          double soft, const std::vector<sfd::BoxSumDistribution>& noise) {
  Gradient gz, gp;
  return o.evaluate(sfd::PoleZeroFilter::pair(zeros, poles), soft, noise, gz, gp);
}

/// Every coefficient's derivative against a central difference of step h.
void check_gradient(const sfd::DetectionObjective& o, std::vector<Section> zeros, std::vector<Section> poles,
                    double soft) {
  const auto filter = sfd::PoleZeroFilter::pair(zeros, poles);
  const auto noise = o.noise_at(filter);
  Gradient gz, gp;
  const double value = o.evaluate(filter, soft, noise, gz, gp);
  CHECK(value == Approx(o.evaluate(filter, soft)).epsilon(1e-12));  // held at its own noise: the objective
  const double h = 1e-7;
  std::vector<std::array<double, 3>> pairs;  // analytic, difference, and which (for the message)
  for (int which = 0; which < 2; ++which) {
    auto& list = which ? poles : zeros;
    const Gradient& g = which ? gp : gz;
    for (std::size_t i = 0; i < list.size(); ++i)
      for (int c = 0; c < 2; ++c) {
        double& coefficient = c ? list[i].a2 : list[i].a1;
        if (c == 1 && coefficient == 0) continue;  // a first-order factor
        const double saved = coefficient;
        coefficient = saved + h;
        const double up = at(o, zeros, poles, soft, noise);
        coefficient = saved - h;
        const double down = at(o, zeros, poles, soft, noise);
        coefficient = saved;
        pairs.push_back({g[i][std::size_t(c)], (up - down) / (2 * h), double(10 * which + c)});
      }
  }
  double size = 0;
  for (const auto& p : pairs) size = std::max(size, std::abs(p[1]));
  for (const auto& p : pairs) {
    CAPTURE(p[2], p[0], p[1]);
    CHECK(p[0] == Approx(p[1]).epsilon(1e-4).margin(1e-4 * size));  // to 1e-4 of the gradient's size
  }
  const std::size_t checked = pairs.size();
  CHECK(checked >= 8);
}

}  // namespace

TEST_CASE("detection gradient: exact for the paper's records, by each threshold rule", "[detection_objective][gradient]") {
  const auto model = sfd::nominal_model(sfd::paper::plant());
  const auto g = sfd::paper::gains<double, sfd::Dynamic, sfd::Dynamic, sfd::Dynamic>();
  const auto kernel = sfd::residual_kernel(model.Al, model.C, g);
  const auto zeros = sfd::sections_of(sfd::eigenvalues(g.K1));
  const auto poles = sfd::sections_of(sfd::eigenvalues(kernel.Phi));
  SECTION("expected over the output noise, fixed thresholds (the paper's preset)") {
    auto a = paper_record(1, 1, 2000, 0.0), b = paper_record(2, 1, 2000, 0.0);
    a.output_noise = b.output_noise = {0.01};
    const std::vector<sfd::DetectionRecord> records{a, b};
    check_gradient(sfd::DetectionObjective(model, records), zeros, poles, 0);
  }
  SECTION("expected, at a target false rate set on calibration runs and on the record itself") {
    auto a = paper_record(1, 1, 2000, 0.0), b = paper_record(2, 1, 2000, 0.0);
    a.output_noise = b.output_noise = {0.01};
    a.false_rate = b.false_rate = 0.05;
    a.calibration = {paper_record(0, 2, 2000, 0.0)};
    a.calibration[0].output_noise = {0.01};
    const std::vector<sfd::DetectionRecord> records{a, b};
    check_gradient(sfd::DetectionObjective(model, records), zeros, poles, 0);
  }
  SECTION("seeded, the logistic surrogate at fixed thresholds") {
    const std::vector<sfd::DetectionRecord> records{paper_record(1, 3), paper_record(2, 4)};
    check_gradient(sfd::DetectionObjective(model, records, 1.0, 2.0), zeros, poles, 0.08);
  }
  SECTION("a counted target false rate has none") {
    auto a = paper_record(1, 3);
    a.false_rate = 0.05;
    const std::vector<sfd::DetectionRecord> records{a};
    const sfd::DetectionObjective o(model, records);
    CHECK_FALSE(o.has_gradient());
    Gradient gz, gp;
    const auto filter = sfd::PoleZeroFilter::pair(zeros, poles);
    CHECK_THROWS_WITH(o.evaluate(filter, 0.08, o.noise_at(filter), gz, gp),
                      "training: a counted target false rate has no gradient here");
  }
}

TEST_CASE("detection gradient: the held noise distribution leaves out little of the expected objective's derivative",
          "[detection_objective][gradient]") {
  // The gradient holds each record's noise distribution at the point (its own
  // dependence on the design is left out, docs/method.md §6): against central
  // differences of the objective with the distribution live, on the paper's gains.
  const auto model = sfd::nominal_model(sfd::paper::plant());
  const auto g = sfd::paper::gains<double, sfd::Dynamic, sfd::Dynamic, sfd::Dynamic>();
  auto zeros = sfd::sections_of(sfd::eigenvalues(g.K1));
  auto poles = sfd::sections_of(sfd::eigenvalues(sfd::residual_kernel(model.Al, model.C, g).Phi));
  for (bool false_rate : {false, true}) {
    auto a = paper_record(1, 1, 2000, 0.0), b = paper_record(2, 1, 2000, 0.0);
    a.output_noise = b.output_noise = {0.01};
    if (false_rate) a.false_rate = b.false_rate = 0.05;
    const std::vector<sfd::DetectionRecord> records{a, b};
    const sfd::DetectionObjective o(model, records);
    Gradient gz, gp;
    const auto filter = sfd::PoleZeroFilter::pair(zeros, poles);
    o.evaluate(filter, 0, o.noise_at(filter), gz, gp);
    double gap = 0, size = 0;
    const double h = 1e-6;
    for (int which = 0; which < 2; ++which) {
      auto& list = which ? poles : zeros;
      const Gradient& held = which ? gp : gz;
      for (std::size_t i = 0; i < list.size(); ++i)
        for (int c = 0; c < 2; ++c) {
          double& coefficient = c ? list[i].a2 : list[i].a1;
          if (c == 1 && coefficient == 0) continue;
          const double saved = coefficient;
          coefficient = saved + h;
          const double up = o.evaluate(sfd::PoleZeroFilter::pair(zeros, poles), 0);
          coefficient = saved - h;
          const double down = o.evaluate(sfd::PoleZeroFilter::pair(zeros, poles), 0);
          coefficient = saved;
          const double live = (up - down) / (2 * h);
          gap += (live - held[i][std::size_t(c)]) * (live - held[i][std::size_t(c)]);
          size += live * live;
        }
    }
    CAPTURE(false_rate, std::sqrt(gap / size));
    CHECK(size > 0);
    CHECK(std::sqrt(gap / size) < 2e-3);  // measured: 5.5e-4 (fixed r_t), 1.3e-4 (target rate)
  }
}
