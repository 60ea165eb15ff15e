// Compiled with -fno-exceptions -fno-rtti (see CMakeLists.txt): the embedded
// subset of sfd (observer, plant, backlash, simulator) must build that way on
// the host too, also where the cross toolchain for the firmware test is absent.

#include <sfd/observer.hpp>
#include <sfd/plant_simulator.hpp>

namespace {
using Dims = sfd::PlantDims<2, 2, 1, 1, 3, 2>;
using Observer = sfd::Observer<float, sfd::ObserverDims<4, 1, 1, 4>>;
using Simulator = sfd::PlantSimulator<float, Dims>;
}  // namespace

float sfd_no_exceptions_instantiate(const sfd::SandwichPlant<float, Dims>& plant, const Observer::Gains& gains) {
  sfd::Problem why;
  auto simulator = Simulator::create(plant, &why);
  if (!simulator) return 0;
  const auto model = sfd::nominal_model(plant);
  auto observer = Observer::create(model.Al, model.B, model.C, gains, &why);
  if (!observer) return 0;
  auto step = simulator->make_step();
  const Simulator::Input u = Simulator::Input::Ones();
  simulator->step(u, Simulator::Disturbance::Zero(), Simulator::Fault::Zero(), step);
  return observer->step(u, step.y)(0);
}
