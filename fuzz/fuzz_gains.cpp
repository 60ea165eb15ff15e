// Any bytes as a gains file (sfd-design's output, sfd-simulate --observer) and as
// a thresholds file (sfd-calibrate's): each reader must return or throw
// sfd::Error, nothing else.
#include <cstddef>
#include <cstdint>
#include <string>

#include "sfd/error.hpp"
#include "sfd_app/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auto gains = sfd::app::parse_gains_json(text, 0.01, "gains.json");
    (void)gains;
  } catch (const sfd::Error&) {
  }
  try {  // the same bytes as a thresholds file of sfd-calibrate
    const auto thresholds = sfd::app::parse_thresholds_json(text, "thresholds.json");
    (void)thresholds;
  } catch (const sfd::Error&) {
  }
  return 0;
}
