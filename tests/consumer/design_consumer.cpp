// Links sfd::design from an installed sfd: one pole-space design of the paper example.
#include <cstdio>

#include <sfd/design/observer_design.hpp>
#include <sfd/paper_example.hpp>

int main() {
  sfd::design::DesignOptions o;
  o.frequencies = {20.0, 6.0};
  o.fault_band = {0.0, 1.0};
  o.starts = 1;
  const auto r = sfd::design::design_observer(sfd::nominal_model(sfd::paper::plant()), 0.01, o);
  std::printf("J/J* = %.6f\n", r.ratio);
  return r.ratio < 1.001 ? 0 : 1;
}
