#pragma once
/// \file simulation.hpp
/// Runs one scenario of a configuration: the true plant, every observer on its
/// u, y, and the alarm rates of docs/method.md §5.1.

#include <cstdint>
#include <string>
#include <vector>

#include "sfd/alarms.hpp"
#include "sfd/evaluation.hpp"
#include "sfd_app/config.hpp"

namespace sfd::app {

/// What the evaluation of one observer's residual gives (docs/method.md §5.1).
struct ObserverEvaluation {
  std::string name;
  double threshold = 0;                ///< r_t used for this observer
  AlarmRates rates;
  std::vector<double> channel_missed;  ///< missed rate per fault channel (NaN: never active)
  std::vector<FaultEvent> events;      ///< detection delays per fault event
  double spectral_radius = 0;          ///< ρ(Ã) of this observer on the plant's base model
};

struct ObserverRun : ObserverEvaluation {
  MatrixXd r;                  ///< samples x p residual
  std::vector<double> r_norm;  ///< the evaluated residual: ‖r(k)‖, or its moving RMS (Config::rms_window)
  std::vector<bool> alarm;     ///< evaluated residual > r_t
};

struct SimulationRun {
  std::string scenario;
  double threshold = 0;
  std::uint64_t seed = 0;
  std::vector<double> k, t;
  MatrixXd u, y, d, f;           ///< samples x (nu, p, q, nf)
  MatrixXd d_star;               ///< samples x (n + 1 + q): the generalised disturbance
  std::vector<bool> fault_active;
  std::vector<ObserverRun> observers;
};

/// Samples k = 0 … N−1 of a signal; Uniform draws come from `seed` (portable).
std::vector<double> signal_samples(const Signal& s, int samples, double sample_time, std::uint64_t seed);

/// Moving RMS over the last `window` samples (fewer at the start), one sample
/// at a time: a common residual evaluation that trades delay for fewer false
/// alarms. The running sum of squares is re-summed now and then against drift.
class MovingRms {
 public:
  /// Throws sfd::Error for window < 1.
  explicit MovingRms(int window);
  double operator()(double x);

 private:
  std::vector<double> squares_;  // ring buffer of the last `window` squares
  std::size_t next_ = 0, count_ = 0, steps_ = 0;
  double sum_ = 0;
};

/// MovingRms over a whole signal.
std::vector<double> moving_rms(const std::vector<double>& x, int window);

/// Gives every sine disturbance a phase drawn uniformly from [0, 2π) by `seed`
/// (portable), as Monte Carlo runs with random phases do.
void draw_disturbance_phases(Config& config, std::uint64_t seed);

/// f(k) of one fault channel from its segments (0 outside every segment; the
/// first segment that contains k wins).
double fault_value(const std::vector<FaultSegment>& segments, int k);

/// Simulates `scenario` with noise seed `seed`. Each signal draws from its own
/// stream, so switching one off leaves the others unchanged.
/// Throws sfd::Error if an observer's residual stops being finite.
/// `consecutive` alarms in a row confirm a detection (docs/method.md §5.1).
SimulationRun simulate(const Config& config, const Scenario& scenario, std::uint64_t seed, std::size_t consecutive = 5);

/// The noise seeds a scenario's threshold rule calibrates on: its own `seeds`,
/// else seed + 1 … seed + 3 (never the evaluation seed itself).
std::vector<std::uint64_t> calibration_seeds(const Scenario& scenario, std::uint64_t seed);

/// Per-observer thresholds of a scenario's rule: the fixed r_t, or from the
/// pooled fault-free residuals (after the transient) of the rule's seeds
/// (default: seed + 1 … seed + 3, never the evaluation seed itself).
std::vector<double> observer_thresholds(const Config& config, const Scenario& scenario, std::uint64_t seed);

/// Writes k, t, inputs, outputs, faults, r_<observer> [, disturbances].
void write_run_csv(const std::filesystem::path& path, const Config& config, const SimulationRun& run,
                   bool with_disturbances);

}  // namespace sfd::app
