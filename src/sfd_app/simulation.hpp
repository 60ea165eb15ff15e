#pragma once
/// \file simulation.hpp
/// Runs one scenario of a configuration: the true plant, every observer on its
/// u, y, and the alarm rates of docs/method.md §5.1.

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "sfd/alarms.hpp"
#include "sfd/evaluation.hpp"
#include "sfd/noise.hpp"
#include "sfd/plant_simulator.hpp"
#include "sfd_app/config.hpp"
#include "sfd_app/output_file.hpp"
#include "sfd_app/svg.hpp"

namespace sfd::app {

/// What the evaluation of one observer's residual gives (docs/method.md §5.1).
/// One alarm event (alarm_events.hpp) as a report lists it; samples from 0.
struct AlarmEventRecord {
  std::size_t start = 0, confirmed_at = 0, cleared_at = 0;
  bool cleared = false;  ///< false: still open at the end of the run
  double peak = 0;       ///< the largest evaluated residual inside it
};

/// The alarms of a run without ground truth: how many samples after the
/// transient were alarms, how many events started and were confirmed, and the
/// first confirmed events (at most AlarmEventSummary::listed).
struct AlarmEventSummary {
  static constexpr std::size_t listed = 100;
  std::size_t evaluated = 0, alarm_samples = 0, events = 0, confirmed_events = 0;
  std::vector<AlarmEventRecord> confirmed;
};

struct ObserverEvaluation {
  std::string name;
  double threshold = 0;                ///< r_t used for this observer
  AlarmEventSummary alarm_events;      ///< needs no fault columns
  AlarmRates rates;
  std::vector<double> channel_missed;  ///< missed rate per fault channel (NaN: never active)
  std::vector<FaultEvent> events;      ///< detection delays per fault event
  double spectral_radius = 0;          ///< ρ(Ã) of this observer on the plant's base model
  std::size_t longest_tail = 0;        ///< AlarmEvaluator::longest_tail: the recovery window its residual needs
  std::size_t tail_false_alarms = 0;   ///< false alarms inside those tails
  std::size_t fault_tail = 0;          ///< FaultResidual::tail: the recovery window the faults' own residual needs
  std::size_t fault_tail_false_alarms = 0;  ///< AlarmEvaluator::false_alarms_within that window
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
  MatrixXd u, y, d, f;           ///< samples x (nu, p, q, nf); y in the model's units (Config::output_scales)
  MatrixXd d_star;               ///< samples x (n + 1 + q): the generalised disturbance
  std::vector<bool> fault_active;
  std::vector<ObserverRun> observers;
};

/// A signal's samples k = 0, 1, … one at a time; Uniform draws come from `seed` (portable).
class SignalSource {
 public:
  SignalSource(const Signal& s, double sample_time, std::uint64_t seed) : s_(&s), T_(sample_time), noise_(seed) {}
  double next();

 private:
  const Signal* s_;
  double T_;
  UniformNoise noise_;
  int k_ = 0;
};

/// Samples k = 0 … N−1 of a signal (SignalSource).
std::vector<double> signal_samples(const Signal& s, int samples, double sample_time, std::uint64_t seed);

/// The true plant under a scenario, one sample at a time: next() draws the
/// inputs, disturbances and faults of sample k and steps the plant; false once
/// all `samples` are done. Every signal has its own noise stream.
class ScenarioStepper {
 public:
  ScenarioStepper(const Config& config, const Scenario& scenario, std::uint64_t seed);
  bool next();
  int k() const { return k_; }
  const VectorXd& u() const { return u_; }
  const VectorXd& d() const { return d_; }
  const VectorXd& f() const { return f_; }
  const std::vector<bool>& active() const { return active_; }  ///< per fault channel: f_j ≠ 0
  const VectorXd& y() const { return step_.y; }
  const VectorXd& d_star() const { return step_.d_star; }
  double x() const { return step_.x; }  ///< the nonlinearity's input x(k)
  double v() const { return step_.v; }  ///< its output v(k)

 private:
  const Config* c_;
  const Scenario* sc_;
  std::vector<SignalSource> inputs_, disturbances_;
  Simulator plant_;
  Simulator::Step step_;
  VectorXd u_, d_, f_;
  std::vector<bool> active_;
  int k_ = -1;
};

/// The last sample the fit of fitted_mu_l() uses: 10^5 samples after the transient at most,
/// so that loading a long configuration stays quick.
inline int mu_l_fit_last(const Config& c) { return std::min(c.samples - 1, c.transient + 99999); }

/// The least-squares slope of v on x, Σ x v / Σ x², over the configuration's fault-free
/// run (its inputs and disturbances, noise seed noise_seed) after the transient, up to
/// mu_l_fit_last(): the base
/// slope that makes δ = v − mu_l·x smallest in energy there ("mu_l": "fit",
/// docs/nonlinearities.md §6). Throws sfd::Error when x is 0 throughout or the slope is not > 0.
double fitted_mu_l(const Config& config);

/// The CSV column of each residual entry: r_<observer> (one output) or r_<observer>_<j>.
std::vector<std::string> residual_columns(const Config& config);

/// alarm_<observer> for every observer, then confirmed_<observer>: 1 where the
/// evaluated residual is above r_t after the transient, and where that alarm
/// belongs to a confirmed alarm event (alarm_events.hpp), else 0.
std::vector<std::string> alarm_columns(const Config& config);

/// The CSV columns of the inputs (their names) and of the outputs (y, or y1 … yp),
/// as a simulation writes them: a recorded log's columns unless told otherwise.
std::vector<std::string> input_columns(const Config& config);
std::vector<std::string> output_columns(const Config& config);

/// Moving RMS over the last `window` samples (fewer at the start), one sample
/// at a time: a common residual evaluation that trades delay for fewer false
/// alarms. The running sum of squares is re-summed now and then against drift.
class MovingRms {
 public:
  /// Throws sfd::Error for window < 1.
  explicit MovingRms(int window);
  double operator()(double x);

 private:
  // The last `window` squares, a ring once full; it grows with the samples seen,
  // so a window longer than the run costs the run's length, not the window's.
  std::vector<double> squares_;
  std::size_t window_ = 1, next_ = 0, steps_ = 0;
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

/// The faults' own residual after each fault: the nominal error dynamics (Ã, B̃f,
/// C̃, D̃f) driven by a scenario's fault signals alone, no noise or disturbance,
/// over each fault-free stretch (cut by the next fault; the last followed past the
/// run's end until ρ(Ã)^j < 1e-9). It does not depend on the threshold or the noise
/// seed, so Monte Carlo makes it once per scenario (docs/method.md §5.1).
class FaultResidual {
 public:
  FaultResidual(const Config& config, const Scenario& scenario, const DynamicGains& gains);
  /// The fault tail: samples after a fault ends that ‖r_f‖ stays above threshold/2,
  /// the longest over the stretches; what `recovery` must be for the false rate to
  /// leave the faults' settling out. 0 without faults.
  std::size_t tail(double threshold) const;

 private:
  std::vector<std::vector<double>> later_max_;  // per stretch: the largest ‖r_f‖ from each sample on
};

/// One FaultResidual per observer of `config`, in its order.
std::vector<FaultResidual> fault_residuals(const Config& config, const Scenario& scenario);

/// Simulates `scenario` with noise seed `seed`. Each signal draws from its own
/// stream, so switching one off leaves the others unchanged.
/// Throws sfd::Error if an observer's residual stops being finite.
/// `consecutive` alarms in a row confirm a detection (docs/method.md §5.1).
/// `fault`: the scenario's fault_residuals() when the caller has them (else made here).
SimulationRun simulate(const Config& config, const Scenario& scenario, std::uint64_t seed, std::size_t consecutive = 5,
                       const std::vector<FaultResidual>* fault = nullptr);

/// The noise seeds a scenario's threshold rule calibrates on: its own `seeds`,
/// else seed + 1 … seed + 3 (never the evaluation seed itself).
std::vector<std::uint64_t> calibration_seeds(const Scenario& scenario, std::uint64_t seed);

/// Per-observer thresholds of a scenario's rule: the fixed r_t, or from the
/// pooled fault-free residuals (after the transient) of the rule's seeds
/// (default: seed + 1 … seed + 3, never the evaluation seed itself).
std::vector<double> observer_thresholds(const Config& config, const Scenario& scenario, std::uint64_t seed);

/// What a run written to files leaves in memory: its evaluation and its plot.
struct StreamedRun {
  std::string scenario;
  std::uint64_t seed = 0;
  std::vector<ObserverEvaluation> observers;
  Figure plot;
};

/// simulate() without holding the run: each sample goes to the CSV (k, t,
/// inputs, outputs, faults, r_<observer> [, disturbances]) and to the evaluation
/// as it is made, so memory does not grow with the samples (the thresholds'
/// calibration keeps only the fault-free values a quantile needs). Same numbers
/// as simulate() (a test holds it). The CSV is left uncommitted, so that a caller
/// can commit it together with the plot (a failure then leaves the old pair).
StreamedRun simulate_to_file(const Config& config, const Scenario& scenario, std::uint64_t seed, std::size_t consecutive,
                             OutputFile& csv, bool with_disturbances);
/// The same, written to `csv` and committed.
StreamedRun simulate_to_file(const Config& config, const Scenario& scenario, std::uint64_t seed, std::size_t consecutive,
                             const std::filesystem::path& csv, bool with_disturbances);

}  // namespace sfd::app
