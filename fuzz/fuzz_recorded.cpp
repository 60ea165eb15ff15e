// Any bytes as a recorded log for the paper example's observers: run_recorded
// must evaluate it or throw sfd::Error, nothing else (and never write a
// non-finite residual).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <sstream>
#include <string>

#include "sfd/error.hpp"
#include "sfd_app/config.hpp"
#include "sfd_app/output_file.hpp"
#include "sfd_app/recorded.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const sfd::app::Config config = sfd::app::load_config(SFD_PAPER_JSON);
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  sfd::app::RecordedOptions o;
  o.fault_columns = {"f"};
  o.time_column = "t";
  o.thresholds = {0.025, 0.025};
  o.transient = 3;
  o.rms_window = size % 2 ? 1 : 4;  // both evaluations
  o.consecutive = 2;
  try {
    sfd::app::OutputFile out("/dev/null");  // a device: written through
    const auto sum = sfd::app::run_recorded(config, in, "log.csv", out, o);
    if (sum.observers.size() != 2) __builtin_trap();
    for (const auto& ob : sum.observers)
      if (ob.rates.faulty + ob.rates.fault_free > sum.rows) __builtin_trap();
  } catch (const sfd::Error&) {
  }
  return 0;
}
