#include "sfd/design/nlopt_driver.hpp"

#include <catch2/catch.hpp>
#include <nlopt.hpp>

using sfd::design::DesignStatus;
using sfd::design::minimise_cobyla;
using sfd::design::SearchProblem;

namespace {

struct Logged {
  std::vector<std::vector<double>> x;
  std::vector<double> f, c;
};

/// min x0 + x1 subject to x0² + x1² ≤ 1 (optimum −√2 at (−1/√2, −1/√2)), every evaluation logged.
SearchProblem circle_problem(Logged& log, int max_evaluations) {
  SearchProblem p;
  p.x0 = {0.5, 0.2};
  p.lower = {-2, -2};
  p.upper = {2, 2};
  p.initial_step = {0.5, 0.5};
  p.max_evaluations = max_evaluations;
  p.has_constraint = true;
  p.evaluate = [&log](const std::vector<double>& x, double& c) {
    c = x[0] * x[0] + x[1] * x[1] - 1;
    log.x.push_back(x);
    log.f.push_back(x[0] + x[1]);
    log.c.push_back(c);
    return x[0] + x[1];
  };
  return p;
}

}  // namespace

TEST_CASE("nlopt driver: converges on a constrained problem", "[design][nlopt]") {
  Logged log;
  auto p = circle_problem(log, 2000);
  p.xtol_rel = 1e-10;
  const auto out = minimise_cobyla(p);
  CHECK(out.feasible);
  CHECK(out.status == DesignStatus::Converged);
  CHECK(out.f == Approx(-std::sqrt(2.0)).epsilon(1e-6));
  CHECK(out.evaluations == int(log.f.size()));
}

TEST_CASE("nlopt driver: returns the best feasible point evaluated, not the last one", "[design][nlopt]") {
  int last_differs = 0;
  for (int budget = 5; budget <= 60; ++budget) {
    CAPTURE(budget);
    Logged log;
    const auto out = minimise_cobyla(circle_problem(log, budget));
    double best = std::numeric_limits<double>::infinity();
    std::size_t at = 0;
    for (std::size_t i = 0; i < log.f.size(); ++i)
      if (log.c[i] <= 0 && log.f[i] < best) best = log.f[i], at = i;
    REQUIRE(out.feasible);
    CHECK(out.f == best);
    CHECK(out.x == log.x[at]);
    last_differs += at + 1 != log.f.size();
    for (const auto& x : log.x) {  // bounds are honoured
      CHECK(std::abs(x[0]) <= 2);
      CHECK(std::abs(x[1]) <= 2);
    }
  }
  CHECK(last_differs > 5);  // the case the guard exists for did occur
}

TEST_CASE("nlopt driver: an infeasible end is reported as infeasible", "[design][nlopt]") {
  SearchProblem p;
  p.x0 = {0.3};
  p.lower = {-1};
  p.upper = {1};
  p.initial_step = {0.2};
  p.max_evaluations = 200;
  p.has_constraint = true;
  p.evaluate = [](const std::vector<double>& x, double& c) {
    c = 1 + x[0] * x[0];  // never ≤ 0
    return x[0];
  };
  const auto out = minimise_cobyla(p);
  CHECK_FALSE(out.feasible);
  CHECK(out.status == DesignStatus::Infeasible);
  CHECK(out.message == "no evaluated point met the constraint");
}

TEST_CASE("nlopt driver: exceptions, NaN, forced stop and roundoff are outcomes", "[design][nlopt]") {
  auto base = [] {
    SearchProblem p;
    p.x0 = {0.0, 0.0};  // zero start: the explicit initial step matters
    p.lower = {-3, -3};
    p.upper = {3, 3};
    p.initial_step = {0.5, 0.5};
    p.max_evaluations = 500;
    return p;
  };
  SECTION("an exception in the objective") {
    auto p = base();
    int n = 0;
    p.evaluate = [&](const std::vector<double>& x, double&) {
      if (++n == 15) throw std::runtime_error("boom");
      return (x[0] - 1) * (x[0] - 1) + (x[1] + 1) * (x[1] + 1);
    };
    const auto out = minimise_cobyla(p);
    CHECK(out.status == DesignStatus::Failed);
    CHECK(out.message == "the objective threw: boom");
    CHECK(out.feasible);  // the best point before the exception is kept
    CHECK(std::isfinite(out.f));
    CHECK(out.evaluations == 15);
  }
  SECTION("NaN values") {
    auto p = base();
    p.evaluate = [](const std::vector<double>& x, double&) {
      return x[0] > 0.2 ? std::nan("") : (x[0] + 1) * (x[0] + 1) + x[1] * x[1];
    };
    const auto out = minimise_cobyla(p);
    CHECK(std::isfinite(out.f));
    CHECK(out.x[0] <= 0.2);
    CHECK(out.f == Approx(0.0).margin(1e-4));
  }
  SECTION("a stop flag") {
    auto p = base();
    std::atomic<bool> stop{false};
    p.stop = &stop;
    int n = 0;
    p.evaluate = [&](const std::vector<double>& x, double&) {
      if (++n == 20) stop = true;
      return x[0] * x[0] + x[1] * x[1] + 1;
    };
    const auto out = minimise_cobyla(p);
    CHECK(out.status == DesignStatus::ForcedStop);
    CHECK(out.evaluations == 20);
    CHECK(out.feasible);
  }
  SECTION("roundoff-limited") {
    auto p = base();
    int n = 0;
    p.evaluate = [&](const std::vector<double>& x, double&) {
      if (++n == 12) throw nlopt::roundoff_limited();
      return x[0] * x[0] + x[1] * x[1];
    };
    const auto out = minimise_cobyla(p);
    CHECK(out.status == DesignStatus::RoundoffLimited);
    CHECK(out.feasible);
  }
  SECTION("the initial step is used from a zero start") {
    auto p = base();
    std::vector<std::vector<double>> xs;
    p.max_evaluations = 5;
    p.evaluate = [&](const std::vector<double>& x, double&) {
      xs.push_back(x);
      return x[0] + x[1];
    };
    minimise_cobyla(p);
    REQUIRE(xs.size() >= 3);
    // COBYLA's first simplex: x0, then a step along each axis.
    CHECK(xs[1][0] + xs[1][1] == Approx(0.5));
    CHECK(std::abs(xs[2][0]) + std::abs(xs[2][1]) == Approx(0.5));
  }
  SECTION("bad problem sizes") {
    auto p = base();
    p.lower = {0};
    p.evaluate = [](const std::vector<double>&, double&) { return 0.0; };
    CHECK_THROWS_AS(minimise_cobyla(p), std::invalid_argument);
  }
}
