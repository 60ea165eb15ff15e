// Small plants from bytes, the way a hostile configuration could give them
// (integrators, poles on or outside the unit circle, unobservable pairs, huge
// or tiny entries): identification of a residual spectrum, the certified
// indices and a pole-space design on a tiny budget must give an answer or throw
// sfd::Error, never crash or hit undefined behaviour.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sfd/design/observer_design.hpp"
#include "sfd/error.hpp"
#include "sfd/indices.hpp"
#include "sfd/spectrum.hpp"

namespace {

struct Bytes {
  const std::uint8_t* data;
  std::size_t size, at = 0;
  std::uint8_t byte() { return at < size ? data[at++] : 0; }
  // Values that matter: 0, ±1, on the unit circle, and a spread of others.
  double value() {
    const std::uint8_t b = byte();
    switch (b % 8) {
      case 0: return 0.0;
      case 1: return 1.0;
      case 2: return -1.0;
      case 3: return std::ldexp(1.0, int(byte() % 80) - 40);
      default: return (double(b) - 128.0) / 64.0;
    }
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Bytes in{data, size};
  const double T = 0.01;
  sfd::SandwichPlant<double, sfd::DynamicDims> plant;
  const int n1 = 1 + in.byte() % 2, n2 = 1 + in.byte() % 2, p = 1;
  auto matrix = [&](int r, int c) {
    sfd::MatrixXd M(r, c);
    for (int i = 0; i < r; ++i)
      for (int j = 0; j < c; ++j) M(i, j) = in.value();
    return M;
  };
  plant.A11 = matrix(n1, n1);
  plant.B11 = matrix(n1, 1);
  plant.C1 = matrix(1, n1);
  plant.A22 = matrix(n2, n2);
  plant.B22 = matrix(n2, 1);
  plant.C2 = matrix(p, n2);
  plant.mu_l = 0.25 + double(in.byte()) / 64.0;
  plant.nonlinearity.m1 = plant.nonlinearity.m2 = 1;
  plant.dA.setZero(n1 + n2, n1 + n2);
  plant.dB.setZero(n1 + n2, 1);
  plant.E = matrix(n1 + n2, 1);
  plant.Dd = matrix(p, 1);
  plant.Bf = matrix(n1 + n2, 1);
  plant.Df = matrix(p, 1);
  try {
    // A residual-like signal from the remaining bytes, any length.
    std::vector<double> signal;
    while (in.at < in.size && signal.size() < 600) signal.push_back(in.value());
    if (signal.size() >= 8) (void)sfd::dominant_frequencies(signal, T, 2, sfd::FrequencyBand{0, 1});
    const auto model = sfd::nominal_model(plant);
    (void)sfd::design_limit(model, sfd::FrequencyBand{0, 1}, T);
    sfd::design::DesignOptions o;
    o.frequencies = {5.0 + double(data[0 % (size ? size : 1)] % 200)};
    o.starts = 1;
    o.max_evaluations = 20;
    const auto r = sfd::design::design_observer(model, T, o);
    if (r.gains.K4.size() > 0 && !(r.spectral_radius < 1)) __builtin_trap();  // a design is stable
  } catch (const sfd::Error&) {
  }
  return 0;
}
