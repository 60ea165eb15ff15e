#pragma once
/// \file config.hpp
/// The JSON description of a system and its scenarios, as read by the apps.
/// Schema: README.md, "Configuration file"; example: examples/paper.json.

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sfd/any_nonlinearity.hpp"
#include "sfd/band.hpp"
#include "sfd/observer.hpp"
#include "sfd/plant.hpp"
#include "sfd/plant_simulator.hpp"
#include "sfd/threshold.hpp"

namespace sfd::app {

/// The tools' plant: sizes and the nonlinearity's type chosen at run time.
using Plant = SandwichPlant<double, DynamicDims, AnyNonlinearity<double>>;
using Simulator = PlantSimulator<double, DynamicDims, AnyNonlinearity<double>>;

/// A signal over samples k = 0 … N−1.
struct Signal {
  enum class Kind { Off, Constant, Sine, Uniform, Csv };
  Kind kind = Kind::Off;
  double value = 0;                          ///< Constant
  double amplitude = 0, frequency = 0, phase = 0, offset = 0;  ///< Sine: offset + a sin(ω T k + phase), ω in rad/s
  double low = 0, high = 0;                  ///< Uniform on [low, high), seeded
  std::vector<double> samples;               ///< Csv: the column, read at load time
  std::string source;                        ///< Csv: "file:column", for messages
  std::filesystem::path file;                ///< Csv: the file read
};

struct NamedSignal {
  std::string name;
  Signal signal;
};

/// f(k) = (1 − t) start + t end on from ≤ k ≤ to, t = (k − from)/(to − from).
struct FaultSegment {
  int from = 0, to = 0;
  double start = 0, end = 0;
};

/// Published figures to print beside the simulated ones, e.g. the paper's.
struct ReferenceRates {
  std::string label;
  double missed = 0, false_alarms = 0;  ///< percent
};

/// A scenario's threshold rule (sfd::ThresholdRule), with the noise seeds of
/// the fault-free runs it is calibrated on.
struct ThresholdRule : sfd::ThresholdRule {
  std::vector<std::uint64_t> seeds;  ///< empty: the evaluation seed + 1 … + 3
};

struct Scenario {
  std::string name;
  std::vector<ReferenceRates> references;
  ThresholdRule rule;
  double threshold = 0;                            ///< fixed rule: alarm when ‖r(k)‖ > threshold
  std::vector<std::vector<FaultSegment>> faults;   ///< per fault channel, in Config::fault_names order
  /// Where the fault pattern's first onset can come [samples, both included]:
  /// the range random onsets are drawn from (onsets.hpp). Unset: anywhere after the transient.
  std::optional<std::array<int, 2>> onsets;
  /// How drawn onsets move the faults ("onset_draw"): the whole pattern by one
  /// shift, or each fault channel by a shift of its own, so that the faults come
  /// in any order and spacing, apart or together.
  enum class OnsetDraw { Pattern, EachFault } onset_draw = OnsetDraw::Pattern;
};

struct ObserverSpec {
  std::string name;
  DynamicGains gains;
};

/// The optional "design" section: defaults for sfd-design.
struct DesignSection {
  std::vector<double> frequencies;      ///< empty: identify from a residual spectrum
  int peaks = 2;                        ///< how many to identify
  std::string identify_with;            ///< observer whose fault-free residual is analysed (default: first with m = 0)
  FrequencyBand fault_band{0, 1};        ///< Ωf [rad/s]
  FrequencyBand disturbance_band{0, 0};  ///< Ωd [rad/s]: [0, π/T] unless the file gives one
  double rho_max = 0.999;
  std::string method = "pole";
  /// Several outputs (docs/method.md §4.2): "every-output", "one-combination", or "" for
  /// the objective's default (every-output for J, one-combination for detection).
  std::string notches;
  std::optional<int> starts;  ///< seeded starts; none given: default_starts()
  std::uint64_t seed = 1;
  int max_evaluations = 3000;
};

struct Config {
  std::filesystem::path source;  ///< the file read
  double sample_time = 0;
  int samples = 0;
  int transient = 0;
  std::uint64_t noise_seed = 0;
  int rms_window = 1;  ///< residual evaluation: RMS of ‖r‖ over this many samples (1: ‖r(k)‖ itself)
  int recovery = 0;    ///< fault-free samples after a fault that the false-alarm rate leaves out (the residual settling)
  Plant plant;  ///< its outputs in the model's units: y_i / output_scales(i) (C2, Dd, Df rows divided)
  /// σ_i, the size of output i in its sensor's units (e.g. its noise level): the
  /// observers see y_i / σ_i, so ‖r‖ weighs every sensor alike. p entries, all 1
  /// unless the file's "output_scales" says otherwise (docs/method.md §5.4).
  Eigen::VectorXd output_scales;
  bool mu_l_fitted = false;  ///< plant.mu_l is fitted_mu_l() of this configuration ("fit", or omitted with "nonlinearity")
  /// A gains file that fixed plant.mu_l (its observer's model), and the value
  /// the configuration's fit gave instead; empty when none did.
  std::string mu_l_from_gains;
  double mu_l_fit = 0;
  std::vector<NamedSignal> inputs;         ///< nu entries
  std::vector<NamedSignal> disturbances;   ///< q entries, columns of E and Dd
  std::vector<std::string> fault_names;    ///< nf entries, columns of Bf and Df
  std::vector<Scenario> scenarios;
  std::vector<ObserverSpec> observers;
  DesignSection design;

  const Scenario& scenario(const std::string& name) const;
  /// Every file this configuration was read from: itself and its signals' CSV files
  /// (which no output of a command may overwrite).
  std::vector<std::filesystem::path> files_read() const;
  /// Switches a disturbance off by name; throws sfd::Error if there is none.
  void disable_disturbance(const std::string& name);
};

/// Measured outputs into the model's units (y_i / σ_i), as a log is read. (Written
/// data go back by y_i·σ_i: the CSV writer and Python's simulate.)
void to_model_units(const Config& c, Eigen::VectorXd& y);
/// Whether any output scale differs from 1 (none given: all 1).
bool has_output_scales(const Eigen::VectorXd& output_scales);
/// Gains between the model's units and a sensor's: K2 and K4 act on r, whose
/// entry i is in units of σ_i in the model, so their column i scales by σ_i.
/// Gains files and a configuration's own gains are in the sensors' units.
DynamicGains gains_in_model_units(DynamicGains g, const Eigen::VectorXd& output_scales);
DynamicGains gains_in_sensor_units(DynamicGains g, const Eigen::VectorXd& output_scales);

/// "note: mu_l = … (fitted: …)" when the configuration fitted mu_l, or
/// "warning: mu_l = … from the gains file …" when a gains file fixed another
/// value than the fit; else empty. Tools print it after their observers are added.
std::string mu_l_note(const Config& config);

/// Reads and validates a configuration. Throws sfd::Error naming the field
/// (e.g. "plant.backlash.m1: must be > 0, got -1") for every problem found.
Config load_config(const std::filesystem::path& path);

/// A configuration's "nonlinearity" object, {"type": …, its parameters}, read and
/// checked; errors name the field under `where`. Types and keys: docs/nonlinearities.md.
AnyNonlinearityParams<double> nonlinearity(const nlohmann::json& j, const std::string& where);

/// The "nonlinearity" object that nonlinearity() reads back to the same parameters.
nlohmann::json nonlinearity_json(const AnyNonlinearityParams<double>& params);

/// load_config on text already read; `path` names it and is the base of relative CSV paths.
Config parse_config(const std::string& json_text, const std::filesystem::path& path);

/// Throws sfd::Error naming `field` unless `name` is 1 to 64 of [A-Za-z0-9_.+-],
/// not starting with '.' or '-': names of scenarios, observers, signals and
/// faults become file names, CSV columns and code comments.
void check_name(const std::string& name, const std::string& field);

/// An observer name made from a gains file's name (its stem, other characters as '_').
std::string name_from_file(const std::filesystem::path& file);

/// Adds an observer whose gains are read from a gains file; throws sfd::Error
/// for a duplicate name, a missing file or gains that do not fit the plant.
void add_observer_from_file(Config& config, const std::string& name, const std::filesystem::path& file);

/// A continuous-time block x' = A x + B u, for sfd-discretize.
struct ContinuousBlock {
  MatrixXd A, B;
};

/// Reads a file {"A": rows, "B": rows or a flat column} (and an optional
/// "description"; any other key is an error). Throws sfd::Error.
ContinuousBlock load_continuous_block(const std::filesystem::path& path);

/// Reads gains {K1 or K1_frequencies, K2, K3, K4} or {L} from a JSON object
/// given as text; `where` prefixes field names in messages.
/// A "plant_fingerprint" key in the file must equal `plant_fingerprint` (unless
/// that is empty): gains are for the plant they were designed for.
DynamicGains parse_gains_json(const std::string& text, double sample_time, const std::string& where,
                       const std::string& plant_fingerprint = "");

/// The part of a gains file every writer gives (parse_gains_json reads it back):
/// K1 … K4, the fingerprint of the plant they were designed for, and their error
/// dynamics. sfd-design adds its design records beside them.
/// It also records mu_l at full precision and where it came from: the gains fix
/// their observer's model, so a configuration that would fit another mu_l takes
/// the stored one (with a warning) instead of refusing the gains.
nlohmann::json gains_record(const DynamicGains& gains, const Config& config);

/// A thresholds file (sfd-calibrate): one r_t per observer for a statistic
/// (‖r‖ after the transient, or its moving RMS), with the evidence behind it.
/// What sfd-calibrate writes as evidence is a record, not read back.
struct CalibratedThreshold {
  std::string observer, gains_fingerprint;
  double threshold = 0;
  nlohmann::json evidence;  ///< the calibration's counts and bounds
};

struct ThresholdsFile {
  std::string plant_fingerprint;
  double sample_time = 0;
  int rms_window = 1, transient = 0;
  nlohmann::json rule, logs;  ///< records: the rule and confidence, the logs used
  std::vector<CalibratedThreshold> observers;
};

nlohmann::json thresholds_json(const ThresholdsFile& file);

/// Reads a thresholds file back (strict keys, as every file of sfd).
ThresholdsFile parse_thresholds_json(const std::string& text, const std::string& where);

/// r_t for each observer of `config`, in order, from the file at `path`.
/// Throws sfd::Error unless the file was calibrated for this plant (fingerprint),
/// sample time, statistic (rms_window) and transient, and holds every observer
/// by name with the gains it was calibrated with.
std::vector<double> thresholds_from_file(const Config& config, const std::filesystem::path& path);

}  // namespace sfd::app
