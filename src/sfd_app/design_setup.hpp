#pragma once
/// \file design_setup.hpp
/// What a design needs from a configuration besides the model: the disturbance
/// frequencies identified from a fault-free residual, and the training records
/// of the detection design. Shared by sfd-design and the Python package.

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sfd/design/detection_design.hpp"
#include "sfd/design/observer_design.hpp"
#include "sfd/detection_objective.hpp"
#include "sfd/spectrum.hpp"
#include "sfd_app/arguments.hpp"
#include "sfd_app/config.hpp"

namespace sfd::app {

/// Seeded starts where neither the command line nor the file gives them: 8, and 32 for
/// a J design (`objective` "j") of several outputs by gradient (`method` other than
/// "gain", the paper's COBYLA), whose search has no bound J* to stop at and keeps
/// improving with starts (docs/method.md §4.6).
int default_starts(const std::string& objective, const std::string& method, Eigen::Index outputs);

/// The J design's options: the command line's where given, else the file's
/// "design" section. The frequencies stay empty when neither gives them.
sfd::design::DesignOptions design_options(const Config& c, const DesignArguments& a);

/// The detection design's options: those of the J design `j` (whose
/// frequencies it starts from) and the command line's free zero pairs.
sfd::design::DetectionOptions detection_options(const sfd::design::DesignOptions& j,
                                                const std::vector<double>& frequencies, const DesignArguments& a);

/// The dominant frequencies of one observer's fault-free residual (docs/method.md §4.2).
struct Identification {
  std::string observer;                  ///< whose residual was analysed
  std::vector<double> frequencies;       ///< [rad/s], as found (strongest first)
  sfd::Spectrum spectrum;                ///< for the spectrum plot
  std::vector<sfd::SpectralPeak> peaks;
  /// Frequencies within a spectral bin of a sine input (the residual shows the
  /// input there, and a zero assigned at it tunes the design to this test
  /// input), and peaks less than 10 times the spectrum's median (noise maxima).
  std::vector<std::string> warnings;
  int first = 0, last = 0;  ///< the samples analysed, k = first … last − 1
};

/// At most this many samples of a run are analysed (2^17: a bin of 2π/(2^17 T),
/// 0.048 rad/s at T = 1 ms), so identification takes O(window) memory and time
/// whatever the run's length (a run of 10^6 samples took 290 MB).
inline constexpr int identification_window = 1 << 17;

/// Runs the configuration without faults and observes it with `observer` (""
/// : the first with m = 0); the `peaks` largest spectral peaks outside
/// `fault_band` of its residual from the transient's end on, over at most
/// identification_window samples (the run stops there). Throws sfd::Error when there is no such observer, its
/// residual is not finite, fewer peaks stand out, or `stop` is raised.
Identification identify(const Config& c, const std::string& observer, int peaks, const FrequencyBand& fault_band,
                        const std::atomic<bool>* stop = nullptr);

/// The half-widths of the random disturbances, if each one only reaches y (a
/// uniform signal whose column of E is zero), scaled by its column of Dd, and
/// switches them in `c` to their mean. Nothing, with the reason in `why`, if
/// a random one drives the plant (its effect then passes the nonlinearity and
/// has no closed form) or the plant has several outputs (the distribution of
/// ‖r + noise‖ has none either).
std::optional<std::vector<double>> output_noise_only(Config& c, std::string* why = nullptr);

/// Training with other disturbance phases draws them from seeds 1001, 1002, …
inline constexpr std::uint64_t first_phase_seed = 1001;
/// Training at drawn fault onsets draws each copy's phases from seeds 2001, 2002, …
inline constexpr std::uint64_t first_onset_seed = 2001;

/// Training records: every scenario of the file, once per seed, or once without
/// its output noise, which the rates then average over (`expected_over`, from
/// output_noise_only, whose `c` has that noise switched off already). A
/// scenario with a target false rate gets a fault-free run of the same seed (or
/// noise) to set r_t on, as sfd-simulate sets it from fault-free runs. With
/// `phases` > 1 every scenario is also trained with other sine-disturbance
/// phases, so that a design cannot rely on one phase relation between them;
/// with `onsets` > 0 also with its whole fault pattern moved to that many
/// onsets spread over its range (onsets.hpp), each under its own drawn phases
/// and at one of the seeds in turn (noise and onset vary together; together
/// they weigh as much as the scenario's own runs), so that it cannot rely on
/// when the faults come.
/// Throws sfd::Error for a scenario whose threshold is a peak factor.
std::vector<sfd::DetectionRecord> training_records(const Config& c, const std::vector<std::uint64_t>& seeds,
                                                   const std::optional<std::vector<double>>& expected_over,
                                                   int phases, int onsets);

/// The detection design's training set as sfd-design and Python build it.
struct Training {
  std::vector<sfd::DetectionRecord> records;
  /// Set: the rates are expected over uniform output noise of these
  /// half-widths (no seed); else the records ran with `seeds`.
  std::optional<std::vector<double>> expected_over;
  std::vector<std::uint64_t> seeds;
  /// Why the records ran with `seeds` although expected training was asked
  /// for (output_noise_only); empty when it was not refused.
  std::string expectation_refused;
  std::string description;  ///< "12 training runs (2 scenarios x seeds 101-106)", for reports
  int onsets = 0;           ///< drawn onsets per scenario (training_records)
};

/// Drawn onsets per scenario where none are asked for, expected or seeded training
/// (with seeded training, at random onsets 4 copies did better on two plants of
/// three and were within 2 % on the third: docs/method.md §6.2).
inline constexpr int default_onsets = 4;

/// Training records of every scenario (training_records), expected over the
/// output noise when `expected` and the noise allows it, else over `seeds`;
/// `onsets` unset: default_onsets.
Training training_set(const Config& c, bool expected, const std::vector<std::uint64_t>& seeds, int phases,
                      std::optional<int> onsets);

}  // namespace sfd::app
