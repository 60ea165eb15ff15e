// Links sfd::design from an installed sfd: its NLopt driver minimises
// x0 + x1 on the unit disc (optimum −√2), so NLopt is found and linked.
#include <cmath>
#include <cstdio>

#include <sfd/design/nlopt_driver.hpp>

int main() {
  sfd::design::SearchProblem p;
  p.x0 = {0.5, 0.2};
  p.lower = {-2, -2};
  p.upper = {2, 2};
  p.initial_step = {0.5, 0.5};
  p.max_evaluations = 2000;
  p.xtol_rel = 1e-10;
  p.has_constraint = true;
  p.evaluate = [](const std::vector<double>& x, double& c) {
    c = x[0] * x[0] + x[1] * x[1] - 1;
    return x[0] + x[1];
  };
  const auto r = sfd::design::minimise_cobyla(p);
  std::printf("minimum %.8f (exact %.8f)\n", r.f, -std::sqrt(2.0));
  return r.feasible && std::abs(r.f + std::sqrt(2.0)) < 1e-6 ? 0 : 1;
}
