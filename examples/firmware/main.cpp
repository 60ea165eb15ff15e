// sfd on a Cortex-M4F: the paper's observer, single precision, built without
// exceptions, RTTI or a heap, run on embedded samples of u(k), y(k). It also
// steps the nonlinear plant model in float (hardware-in-the-loop style), with the
// nonlinearity type that samples.hpp names (the paper's backlash, or a hysteresis).
// Every value goes out over semihosting as the hexadecimal bits of the float,
// so the host compares exactly what was computed here.
//
// observer.hpp (the gains) comes from `sfd-embed`; samples.hpp (u, y, d, f and
// the plant) from the test's reference program. See README.md in this folder.

#include <array>
#include <cstdint>
#include <cstring>

#include <sfd/plant_simulator.hpp>
#include <sfd/recentred_observer.hpp>

#include "observer.hpp"
#include "samples.hpp"
#include "semihosting.hpp"

namespace {

namespace obs = sfd_observer;
namespace data = firmware_samples;

// Re-centred along the model's free directions (none: the plain observer), so that a
// drifting output (a motor's angle) does not make the float rounding grow.
using Observer =
    sfd::RecentredObserver<float, sfd::ObserverDims<obs::n, obs::nu, obs::p, obs::m>, obs::free_directions>;
using Dims = sfd::PlantDims<data::n1, data::n2, data::nu, data::p, data::q, data::nf>;
using Simulator = sfd::PlantSimulator<float, Dims, data::Nonlinearity>;

/// A row-major R×C view of a generated array (column vectors stay column-major, as Eigen wants).
template <int R, int C, std::size_t S>
auto view(const std::array<float, S>& a, std::size_t offset = 0) {
  static_assert(S >= std::size_t(R) * C);
  constexpr int order = (C == 1 && R != 1) ? Eigen::ColMajor : Eigen::RowMajor;
  return Eigen::Map<const Eigen::Matrix<float, R, C, order>>(a.data() + offset);
}

// The per-sample work, kept out of line so its size and instructions can be read off the ELF.
__attribute__((noinline)) const Observer::Output& observer_sample(Observer& o, const Observer::Input& u,
                                                                  const Observer::Output& y) {
  return o.step(u, y);
}
__attribute__((noinline)) void plant_sample(Simulator& s, const Simulator::Input& u, const Simulator::Disturbance& d,
                                            const Simulator::Fault& f, Simulator::Step& out) {
  s.step(u, d, f, out);
}

/// "<tag> <k> <8 hex digits of the float's bits>[ <extra>]\n"
void emit(char tag, int k, float value, int extra = -1) {
  char line[32];
  int at = 0;
  line[at++] = tag;
  line[at++] = ' ';
  char digits[12];
  int nd = 0;
  do digits[nd++] = char('0' + k % 10); while ((k /= 10) > 0);
  while (nd) line[at++] = digits[--nd];
  line[at++] = ' ';
  std::uint32_t bits;
  std::memcpy(&bits, &value, sizeof bits);
  for (int shift = 28; shift >= 0; shift -= 4) line[at++] = "0123456789abcdef"[(bits >> shift) & 0xF];
  if (extra >= 0) {
    line[at++] = ' ';
    line[at++] = char('0' + extra);
  }
  line[at++] = '\n';
  line[at] = '\0';
  semihosting::write(line);
}

/// What create() refused, named on the console; the exit status is failure.
int rejected(const char* what, const sfd::Problem& why) {
  semihosting::write("firmware: ");
  semihosting::write(what);
  semihosting::write(" rejected at ");
  semihosting::write(why.field);
  semihosting::write("\n");
  return 1;
}

Simulator::Plant plant() {
  Simulator::Plant p;
  p.A11 = view<data::n1, data::n1>(data::A11);
  p.B11 = view<data::n1, data::nu>(data::B11);
  p.C1 = view<1, data::n1>(data::C1);
  p.A22 = view<data::n2, data::n2>(data::A22);
  p.B22 = view<data::n2, 1>(data::B22);
  p.C2 = view<data::p, data::n2>(data::C2);
  p.nonlinearity = data::nonlinearity();
  p.mu_l = data::mu_l;
  constexpr int n = data::n1 + data::n2;
  p.dA = view<n, n>(data::dA);
  p.dB = view<n, data::nu>(data::dB);
  p.E = view<n, data::q>(data::E);
  p.Dd = view<data::p, data::q>(data::Dd);
  p.Bf = view<n, data::nf>(data::Bf);
  p.Df = view<data::p, data::nf>(data::Df);
  return p;
}

}  // namespace

extern "C" int firmware_main() {
  static_assert(obs::n == data::n1 + data::n2 && obs::nu == data::nu && obs::p == data::p,
                "observer.hpp and samples.hpp describe different systems");
  sfd::Problem why;
  auto observer = Observer::create(view<obs::n, obs::n>(obs::Al), view<obs::n, obs::nu>(obs::B),
                                   view<obs::p, obs::n>(obs::C),
                                   Observer::Gains{view<obs::m, obs::m>(obs::K1), view<obs::m, obs::p>(obs::K2),
                                                   view<obs::n, obs::m>(obs::K3), view<obs::n, obs::p>(obs::K4)},
                                   view<obs::n, obs::free_directions>(obs::V),
                                   view<obs::free_directions, obs::n>(obs::W), &why);
  if (!observer) return rejected("observer", why);
  auto simulator = Simulator::create(plant(), &why);
  if (!simulator) return rejected("plant", why);
  semihosting::write("sfd firmware: observer and plant in float, no exceptions, no heap\n");

  auto step = simulator->make_step();
  for (int k = 0; k < data::count; ++k) {
    const auto u = view<data::nu, 1>(data::u, std::size_t(k) * data::nu);
    const auto& r = observer_sample(*observer, u, view<data::p, 1>(data::y, std::size_t(k) * data::p));
    for (int i = 0; i < data::p; ++i) emit('r', k, r(i));
    plant_sample(*simulator, u, view<data::q, 1>(data::d, std::size_t(k) * data::q),
                 view<data::nf, 1>(data::f, std::size_t(k) * data::nf), step);
    for (int i = 0; i < data::p; ++i) emit('y', k, step.y(i), step.branch);
  }
  semihosting::write("done\n");
  return 0;
}
