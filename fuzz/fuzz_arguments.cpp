// Any bytes as a command line of any of the seven tools (the first byte
// picks the tool, NUL separates the arguments): parsing must end in
// arguments that satisfy the tool's rules, help text, or one clean error line
// with exit code 1 or 2. Anything else (another exception, a crash, a broken
// rule) aborts, which libFuzzer reports.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "sfd_app/arguments.hpp"

namespace {

void require(bool ok) {
  if (!ok) std::abort();
}

/// One line "tool: error: ...\n" without control bytes, help with a usage line,
/// or the version line "tool X.Y.Z\n".
void check_message(const sfd::app::ParseOutcome& p, const std::string& tool) {
  require(p.exit_code >= -1 && p.exit_code <= 2);
  if (p.run()) return require(p.message.empty());
  if (p.exit_code == 0)
    return require(p.message.find("Usage") != std::string::npos ||
                   (p.message.compare(0, tool.size() + 1, tool + " ") == 0 && p.message.back() == '\n' &&
                    p.message.find('\n') == p.message.size() - 1));
  const std::string prefix = tool + ": error: ";
  require(p.message.compare(0, prefix.size(), prefix) == 0);
  require(p.message.back() == '\n');
  for (std::size_t i = 0; i + 1 < p.message.size(); ++i) {
    const auto c = static_cast<unsigned char>(p.message[i]);
    require(c >= 0x20 && c != 0x7f);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  std::vector<std::string> words{"tool"};
  std::string word;
  for (std::size_t i = 1; i < size && words.size() < 64; ++i) {
    if (data[i] == 0) {
      words.push_back(word);
      word.clear();
    } else {
      word += char(data[i]);
    }
  }
  if (!word.empty() && words.size() < 64) words.push_back(word);
  std::vector<const char*> argv;
  for (const auto& w : words) argv.push_back(w.c_str());
  const int argc = int(argv.size());

  switch (data[0] % 7) {
    case 0: {
      sfd::app::SimulateArguments a;
      const auto p = sfd::app::parse_simulate_arguments(argc, argv.data(), a);
      check_message(p, "sfd-simulate");
      if (p.run()) {
        require(a.consecutive >= 1 && a.consecutive <= 100000);
        for (const auto& [name, file] : a.observers) require(!name.empty() && !file.empty());
        require(!a.rms_window || *a.rms_window >= 1);
      }
      break;
    }
    case 1: {
      sfd::app::DesignArguments a;
      const auto p = sfd::app::parse_design_arguments(argc, argv.data(), a);
      check_message(p, "sfd-design");
      if (p.run()) {
        require(a.train_noise == "expected" || a.train_noise == "seeds");
        if (a.train_noise == "seeds")  // expected training uses no seed (sfd-design checks a fall-back itself)
          for (auto s : a.eval_seeds)
            for (auto t : a.train_seeds) require(s != t);
        require(a.objective == "j" || a.objective == "detection");
        require(a.method.empty() || a.method == "pole" || a.method == "gain");
        require(a.fault_band.empty() || a.fault_band.size() == 2);
        require(a.disturbance_band.empty() || a.disturbance_band.size() == 2);
        require(a.free_zero_pairs >= 0 && a.free_zero_pairs <= 4);
        require(a.shift >= 0 && a.shift <= 1000000);
        require(!a.starts || *a.starts >= 1);
        require(!a.max_time || (std::isfinite(*a.max_time) && *a.max_time >= 0.001));
      }
      break;
    }
    case 2: {
      sfd::app::CalibrateArguments a;
      const auto p = sfd::app::parse_calibrate_arguments(argc, argv.data(), a);
      check_message(p, "sfd-calibrate");
      if (p.run()) {
        require(!a.logs.empty());
        require(!(a.false_rate && a.max_factor));
        require(!a.false_rate || (*a.false_rate > 0 && *a.false_rate < 1));
        require(a.confidence > 0 && a.confidence < 1 && a.hold_out >= 0 && a.hold_out < 1);
      }
      break;
    }
    case 3: {
      sfd::app::MonitorArguments a;
      const auto p = sfd::app::parse_monitor_arguments(argc, argv.data(), a);
      check_message(p, "sfd-monitor");
      if (p.run()) {
        require(a.bad_rows == "stop" || a.bad_rows == "skip");
        require(a.events == "all" || a.events == "confirmed");
        require(a.consecutive >= 1);
        require(a.thresholds_file.empty() || !a.threshold);
      }
      break;
    }
    case 4: {
      sfd::app::DiscretizeArguments a;
      const auto p = sfd::app::parse_discretize_arguments(argc, argv.data(), a);
      check_message(p, "sfd-discretize");
      if (p.run()) {
        require(std::isfinite(a.sample_time) && a.sample_time > 0);
        require(!(a.summary_json == "-" && (a.output.empty() || a.output == "-")));
      }
      break;
    }
    case 5: {
      sfd::app::AnalyzeArguments a;
      const auto p = sfd::app::parse_analyze_arguments(argc, argv.data(), a);
      check_message(p, "sfd-analyze");
      if (p.run()) {
        require(a.observer.empty() || a.gains.empty());
        require(a.fault_band.empty() || a.fault_band.size() == 2);
      }
      break;
    }
    default: {
      sfd::app::EmbedArguments a;
      const auto p = sfd::app::parse_embed_arguments(argc, argv.data(), a);
      check_message(p, "sfd-embed");
      if (p.run()) require(a.observer.empty() || a.gains.empty());
      break;
    }
  }
  return 0;
}
