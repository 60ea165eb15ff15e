#include "sfd/design/nonsmooth_bfgs.hpp"

#include <cmath>

#include <catch2/catch.hpp>

using sfd::design::DesignStatus;
using sfd::design::minimise_nonsmooth_bfgs;
using sfd::design::SearchProblem;

TEST_CASE("nonsmooth BFGS: a smooth quadratic, a nonsmooth max and a wall of +inf", "[design][bfgs]") {
  SearchProblem p;
  p.max_evaluations = 5000;
  SECTION("an ill-conditioned quadratic: the minimiser to 1e-6") {
    p.x0 = {3, -2, 1};
    p.evaluate_with_gradient = [](const std::vector<double>& x, std::vector<double>& g) {
      const double a[] = {1, 100, 1e4};
      double f = 0;
      for (int i = 0; i < 3; ++i) f += 0.5 * a[i] * (x[i] - 1) * (x[i] - 1), g[i] = a[i] * (x[i] - 1);
      return f;
    };
    const auto out = minimise_nonsmooth_bfgs(p);
    CHECK(out.status == DesignStatus::Converged);
    for (double v : out.x) CHECK(v == Approx(1).margin(1e-6));
    // A coarse xtol_rel ends the same run sooner, further from the minimiser.
    p.xtol_rel = 1e-2;
    const auto coarse = minimise_nonsmooth_bfgs(p);
    CHECK(coarse.message == "the step fell below xtol_rel");
    CHECK(coarse.evaluations < out.evaluations);
  }
  SECTION("max(|x1|, 2|x2 - 1|) + 0.1 x3^2: nonsmooth at its minimiser (0, 1, 0)") {
    p.x0 = {2, -1, 3};
    p.evaluate_with_gradient = [](const std::vector<double>& x, std::vector<double>& g) {
      const double a = std::abs(x[0]), b = 2 * std::abs(x[1] - 1);
      g = {0, 0, 0.2 * x[2]};
      if (a >= b) g[0] = x[0] >= 0 ? 1 : -1;
      else g[1] = x[1] >= 1 ? 2 : -2;
      return std::max(a, b) + 0.1 * x[2] * x[2];
    };
    const auto out = minimise_nonsmooth_bfgs(p);
    CHECK(out.f < 1e-4);  // from 6.9
    CHECK(out.feasible);
  }
  SECTION("+inf beyond x1 >= 1: never accepted; the run may stop at the wall short of the minimum 1") {
    p.x0 = {3, 0};
    p.evaluate_with_gradient = [](const std::vector<double>& x, std::vector<double>& g) {
      if (x[0] < 1) return std::numeric_limits<double>::infinity();
      g = {2 * x[0], 2 * (x[1] - 1)};
      return x[0] * x[0] + (x[1] - 1) * (x[1] - 1);
    };
    const auto out = minimise_nonsmooth_bfgs(p);
    CHECK(out.x[0] >= 1);
    CHECK(out.f < 1.2);  // from 10: most of the way, though a wall stops the line search
    CHECK(std::isfinite(out.f));
  }
  SECTION("an infeasible start, a throwing objective, the budget") {
    p.x0 = {0};
    p.evaluate_with_gradient = [](const std::vector<double>&, std::vector<double>&) {
      return std::numeric_limits<double>::infinity();
    };
    CHECK(minimise_nonsmooth_bfgs(p).status == DesignStatus::Infeasible);
    p.evaluate_with_gradient = [](const std::vector<double>& x, std::vector<double>& g) -> double {
      if (x[0] < -0.5) throw std::runtime_error("bad");
      g = {1};
      return x[0];  // unbounded below: only the budget or the throw ends it
    };
    p.max_evaluations = 200;
    const auto out = minimise_nonsmooth_bfgs(p);
    CHECK(out.evaluations <= 200);
    CHECK(out.x[0] >= -0.5);
    CHECK(std::isfinite(out.f));
  }
}
