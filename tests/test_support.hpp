#pragma once
// Helpers shared by the tests: a random stable sandwich plant and the LTI
// replay of docs/method.md §3 used as the independent truth for the observer.

#include <cstdint>
#include <filesystem>
#include <random>
#include <string>

#include <unistd.h>

#include "sfd/alarms.hpp"
#include "sfd/detection_objective.hpp"
#include "sfd/error_dynamics.hpp"
#include "sfd/paper_example.hpp"
#include "sfd/plant.hpp"

namespace sfd::test {

/// `name` in a temporary folder of this process's own: tests run in parallel, and two
/// build trees' tests may run at once.
inline std::filesystem::path scratch(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("sfd-tests-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir / name;
}

/// The paper's example as the tools read it.
inline const std::filesystem::path paper_json = std::filesystem::path(SFD_SOURCE_DIR) / "examples" / "paper.json";

/// A uniform draw on [low, high) from the top 53 bits of one engine output, as
/// sfd::UniformNoise draws: the same numbers with every standard library
/// (std::uniform_real_distribution's are implementation-defined).
struct Uniform {
  double low = 0, high = 1;
  double operator()(std::mt19937_64& rng) const { return low + (high - low) * double(rng() >> 11) * 0x1.0p-53; }
};

inline MatrixXd random_matrix(std::mt19937_64& rng, Eigen::Index r, Eigen::Index c, double scale = 1.0) {
  const Uniform u{-scale, scale};
  MatrixXd M(r, c);
  for (Eigen::Index j = 0; j < c; ++j)
    for (Eigen::Index i = 0; i < r; ++i) M(i, j) = u(rng);
  return M;
}

/// A random stable square matrix with spectral radius `radius`.
MatrixXd random_stable(std::mt19937_64& rng, Eigen::Index n, double radius);

/// A random n×n matrix with poles on the unit circle (kind 0: z = 1, 1: z = 1
/// twice in a Jordan block, a double integrator, 2: z = −1, 3: a pair e^{±jθ})
/// beside stable ones, hidden by a random similarity. `T` is the Jordan block's step.
MatrixXd with_circle_poles(std::mt19937_64& rng, Eigen::Index n, int kind, double T = 0.001);

/// A random plant of the given sizes with stable blocks and a random backlash.
SandwichPlant<double, DynamicDims> random_plant(std::mt19937_64& rng, Eigen::Index n1, Eigen::Index n2,
                                                Eigen::Index nu, Eigen::Index p, Eigen::Index q, Eigen::Index nf);

/// `plant` with its backlash replaced by the nonlinearity `params`, and mu_l by its suggestion.
template <typename N, typename Dims>
SandwichPlant<double, Dims, N> with_nonlinearity(const SandwichPlant<double, Dims>& plant,
                                                 const typename N::Params& params) {
  SandwichPlant<double, Dims, N> p;
  p.A11 = plant.A11;
  p.B11 = plant.B11;
  p.C1 = plant.C1;
  p.A22 = plant.A22;
  p.B22 = plant.B22;
  p.C2 = plant.C2;
  p.nonlinearity = params;
  p.mu_l = params.suggested_mu_l();
  p.dA = plant.dA;
  p.dB = plant.dB;
  p.E = plant.E;
  p.Dd = plant.Dd;
  p.Bf = plant.Bf;
  p.Df = plant.Df;
  return p;
}

/// Drives (Ã, B̃d, B̃f, C̃, D̃d, D̃f) from ξ(0) = 0 with recorded d*(k) (rows of
/// `d_star`) and f(k) (rows of `f`); returns r(k) as rows.
MatrixXd replay_error_dynamics(const ErrorDynamics<double>& s, const MatrixXd& d_star, const MatrixXd& f);

/// The paper's plant under fault type 1 or 2 (0: none), noise seed `seed`
/// (output noise uniform on ±noise_halfwidth), as a detection record.
DetectionRecord paper_record(int type, std::uint64_t seed, int samples = 2000, double noise_halfwidth = 0.01);

/// The slow obvious way to a record's rates: sfd::Observer sample by sample, then sfd::alarm_rates.
AlarmRates observer_rates(const NominalModel<double, paper::Dims>& model, const DynamicGains& g,
                          const DetectionRecord& r);

}  // namespace sfd::test
