#pragma once
// The command lines of sfd-simulate, sfd-design and sfd-embed, parsed and
// checked without touching a file, so that the apps' mains only run what was
// asked and a fuzzer can drive the parsing alone.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sfd_app/exit_code.hpp"
#include "sfd_app/log_reader.hpp"

namespace sfd::app {

/// Parsing either leaves the arguments to run (exit_code < 0) or says how to
/// exit now: ExitCode::Done with help text (print on stdout), BadCommandLine for
/// a malformed command line, BadInput for values that parse but cannot be used
/// (print `message` on stderr).
struct ParseOutcome {
  int exit_code = -1;
  std::string message;  ///< help text, or one line "sfd-xxx: error: ...\n"
  bool run() const { return exit_code < 0; }
};

/// "tool: error: what" on one line: a message may quote a command line or a
/// file's bytes, so newlines become "\\n" and other control bytes (ESC…) '?'.
std::string error_line(const char* tool, const std::string& what, const char* suffix = "");

/// How a recorded log is read: the options --recorded, sfd-calibrate and
/// sfd-monitor share (log_reader.hpp's LogColumns).
struct LogArguments {
  std::string time_column;
  double time_tolerance = 0.01;
  /// Empty: the columns a simulation writes (input_columns, output_columns).
  std::vector<std::string> u_columns, y_columns, fault_columns;
  std::string decimal = "auto";  ///< auto, point or comma
};

struct SimulateArguments : LogArguments {
  std::string config;
  std::vector<std::string> scenarios, disabled;
  std::vector<std::pair<std::string, std::string>> observers;  ///< --observer NAME=GAINS.json
  std::optional<std::uint64_t> seed;
  std::string out_dir = "sfd-out";
  bool with_disturbances = false;
  std::size_t consecutive = 5;
  std::string recorded, recorded_out;  ///< recorded_out empty: OUT_DIR/recorded.csv
  std::optional<double> threshold;
  std::string thresholds_file;  ///< --thresholds: a file of sfd-calibrate
  std::size_t monte_carlo_runs = 0;
  unsigned threads = 0;
  bool random_phases = false;
  int random_onsets = 0;  ///< --monte-carlo at this many random onset sets (0: the file's onsets)
  std::optional<int> rms_window, recovery;
  bool check = false;  ///< load and check the files only
  std::string summary_json;         ///< empty: none; "-": stdout
  std::vector<std::string> merge;   ///< Monte Carlo summaries to merge (no config then)
};

/// The limits of the design's counts, one set for the command line and Python:
/// each bounds the work and memory a value asks for.
struct DesignLimits {
  static constexpr int starts = 1000000, free_zero_pairs = 4, train_phases = 100, train_onsets = 100,
                       onset_sets = 1000, peaks = 1000;
  static constexpr double weight = 1e6;  ///< missed_weight, false_weight
};

/// Throws sfd::Error naming the field as Python spells it ("train_phases") if a
/// count or weight of the detection design lies outside DesignLimits (the
/// command line checks the same limits as it parses).
void check_detection_limits(int starts, int free_zero_pairs, int train_phases, std::optional<int> train_onsets,
                            double missed_weight, double false_weight);

struct DesignArguments {
  std::string config, output = "gains.json", method, header, notches;
  std::optional<int> starts, max_evaluations, peaks;
  std::optional<double> max_time;  ///< seconds after which the searches stop and keep their best (--max-time)
  std::optional<std::uint64_t> seed;
  std::optional<double> rho_max;
  std::vector<double> fault_band, disturbance_band, frequencies;
  bool quiet = false;
  std::string objective = "j";
  std::string train_noise;  ///< "expected" or "seeds" (after parsing; the default depends on --train-seeds)
  std::vector<std::uint64_t> train_seeds{101, 102, 103, 104, 105, 106}, eval_seeds;  ///< eval: 1..20 by default
  int shift = 150, free_zero_pairs = 2;
  double missed_weight = 1, false_weight = 1;  ///< detection: the objective's weights
  std::string detection_search = "gradient";  ///< detection: "gradient" or "cobyla"
  int train_phases = 1;  ///< detection: training runs per scenario, the first with the file's disturbance phases
  std::optional<int> train_onsets;  ///< detection: copies of each scenario at drawn onsets (unset: training_set's default)
  int onset_sets = 20;   ///< detection: onset sets of the random-onset evaluation (0: none)
  std::string frequency_axis = "log", magnitude = "abs";  ///< how the frequency plots are drawn
  std::string summary_json;  ///< empty: none; "-": stdout
};

struct EmbedArguments {
  std::string config, observer, gains, output = "observer.hpp", name_space = "sfd_observer", summary_json;
  bool use_double = false;
};

/// Throws sfd::Error if an evaluation seed is also a training seed: training
/// and evaluation never share seeds.
void check_disjoint_seeds(const std::vector<std::uint64_t>& train, const std::vector<std::uint64_t>& eval);

ParseOutcome parse_simulate_arguments(int argc, const char* const* argv, SimulateArguments& out);

struct CalibrateArguments : LogArguments {
  std::string config, output = "thresholds.json", summary_json;
  std::vector<std::string> logs;
  std::vector<std::pair<std::string, std::string>> observers;  ///< --observer NAME=GAINS.json
  std::optional<double> false_rate, max_factor;  ///< neither: the configuration's first scenario rule that calibrates
  double confidence = 0.95, hold_out = 0.5;
  std::optional<int> rms_window;
};

ParseOutcome parse_calibrate_arguments(int argc, const char* const* argv, CalibrateArguments& out);

struct MonitorArguments : LogArguments {
  std::string config, input = "-";
  std::vector<std::pair<std::string, std::string>> observers;  ///< --observer NAME=GAINS.json
  std::string thresholds_file, scenario;
  std::optional<double> threshold;
  std::optional<std::uint64_t> seed;
  std::optional<int> rms_window;
  bool follow = false;
  std::string bad_rows = "stop";  ///< stop or skip
  std::string events = "all";     ///< all or confirmed
  std::size_t consecutive = 5, clear_after = 0;  ///< clear_after 0: consecutive
};

ParseOutcome parse_monitor_arguments(int argc, const char* const* argv, MonitorArguments& out);

/// The log options as log_reader.hpp takes them. Throws sfd::Error for a bad --decimal.
LogColumns log_columns(const LogArguments& a);
ParseOutcome parse_design_arguments(int argc, const char* const* argv, DesignArguments& out);
struct DiscretizeArguments {
  std::string input, output, summary_json;  ///< output empty: stdout
  double sample_time = 0;
};

struct AnalyzeArguments {
  std::string config, observer, gains, summary_json;  ///< summary_json empty: none; "-": stdout
  std::vector<double> fault_band, disturbance_band;
};

ParseOutcome parse_discretize_arguments(int argc, const char* const* argv, DiscretizeArguments& out);
ParseOutcome parse_analyze_arguments(int argc, const char* const* argv, AnalyzeArguments& out);
ParseOutcome parse_embed_arguments(int argc, const char* const* argv, EmbedArguments& out);

}  // namespace sfd::app
