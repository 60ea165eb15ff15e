// Simulate the paper's plant with an abrupt actuator fault and run the
// published robust observer on u, y: the residual jumps when the fault starts.
#include <cmath>
#include <cstdio>

#include <sfd/observer.hpp>
#include <sfd/paper_example.hpp>
#include <sfd/plant_simulator.hpp>

int main() {
  using Dims = sfd::paper::Dims;  // n1 = n2 = 2, one input, one output, 3 disturbances, 2 faults
  const auto plant = sfd::paper::plant<double, Dims>();
  const auto model = sfd::nominal_model(plant);  // backlash replaced by mu_l = 1 (docs/method.md §1.4)

  sfd::PlantSimulator<double, Dims> sim(plant);
  sfd::ObserverFor<double, Dims, 4> observer(model, sfd::paper::gains());
  auto step = sim.make_step();

  double before = 0, during = 0;  // peak |r| before and during the fault
  for (int k = 0; k < 600; ++k) {
    const double t = k * sfd::paper::sample_time;
    sfd::Vector<double, 1> u{6 * std::sin(6 * t)};
    sfd::Vector<double, 3> d{std::sin(20 * t), 0.5 * std::sin(20 * t + 1), 0.0};
    sfd::Vector<double, 2> f{k >= 400 ? 0.3 : 0.0, 0.0};  // actuator fault from k = 400
    sim.step(u, d, f, step);
    const double r = observer.step(u, step.y)(0);
    if (k >= 200 && k < 400) before = std::fmax(before, std::fabs(r));
    if (k >= 400) during = std::fmax(during, std::fabs(r));
  }
  std::printf("peak |r| before the fault %.4f, during %.4f\n", before, during);
  return during > before ? 0 : 1;
}
