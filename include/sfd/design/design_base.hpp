#pragma once
/// \file design/design_base.hpp
/// What every design takes and returns, whatever it optimises: the assigned
/// frequencies, bands, margin and multistart budget; the gains and their
/// certified figures (J, J*, ρ(Ã)), with how the search ended.

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "../band.hpp"
#include "../band_extremum.hpp"
#include "../observer.hpp"
#include "../plant.hpp"
#include "nlopt_driver.hpp"

namespace sfd::design {

/// How far an assigned frequency is nulled when there are several outputs
/// (docs/method.md §4.2).
enum class NotchReach {
  EveryOutput,     ///< one block per output and frequency (m = 2hp): no trace in any output
  OneCombination,  ///< one block per frequency (m = 2h): no trace in one combination of the outputs
};

struct SearchOptions {
  std::vector<double> frequencies;                ///< ω assigned by K1 [rad/s]
  NotchReach notches = NotchReach::EveryOutput;   ///< with several outputs
  std::optional<FrequencyBand> disturbance_band;  ///< Ωd; none: [0, π/T]
  FrequencyBand fault_band{0, 1};                 ///< Ωf [rad/s]
  double rho_max = 0.999;                         ///< stability margin: ρ(Ã) ≤ ρmax
  int starts = 8;                                 ///< seeded starts
  std::uint64_t seed = 1;
  int max_evaluations = 3000;                     ///< per start (and stage)
  const std::atomic<bool>* stop = nullptr;        ///< raised: stop, keeping the best so far
};

/// How many blocks of K1 each assigned frequency gets on a plant of `outputs` outputs.
inline int notch_copies(NotchReach reach, Eigen::Index outputs) {
  return reach == NotchReach::EveryOutput ? int(outputs) : 1;
}

/// Throws sfd::Error for options no search can run with: ρmax outside (0, 1),
/// no start, no budget, no frequency to assign, a bad band. Returns Ωd.
FrequencyBand validate(const SearchOptions& options, double sample_time);

struct DesignReport {
  DesignStatus status = DesignStatus::Failed;
  std::string message;
  DynamicGains gains;               ///< empty (K4 of size 0) when the design found none
  Eigen::VectorXcd poles;           ///< eig(Ã) of the gains
  PerformanceIndex index;           ///< certified, from the gains
  BandExtremum limit;               ///< J* (docs/method.md §4.4), certified
  std::string no_bound;             ///< why J* bounds nothing here; "" where it is a bound
  double ratio = 0;                 ///< J / J*; NaN where J* is no bound
  std::vector<std::string> warnings;  ///< what a user should know before trusting the design
  double spectral_radius = 0;       ///< ρ(Ã)
  int evaluations = 0;
  int best_start = 0;               ///< 1-based
  double seconds = 0;
};

/// Fills the figures of `report.gains` on the model: poles, ρ(Ã), the
/// certified index over the bands, J* (`limit`, from design_limit) and J/J*,
/// and the warnings of a margin
/// reached, a band that leaves the faults' frequencies to the disturbances, or
/// an index the level-set test could not certify.
void certify(DesignReport& report, const DynamicModel& model, const FrequencyBand& disturbance_band,
             const FrequencyBand& fault_band, double sample_time, double rho_max, const BandExtremum& limit);

}  // namespace sfd::design
