// Any bytes as a system description: parse_config (what load_config runs on a
// file's text) must return a Config or throw sfd::Error — never crash, throw
// anything else, hang or take unbounded memory (libFuzzer's -timeout and
// -rss_limit_mb catch the last two). Relative CSV paths resolve under fuzz/.
#include <cstddef>
#include <cstdint>
#include <string>

#include "sfd/error.hpp"
#include "sfd_app/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auto config = sfd::app::parse_config(text, "fuzz/config.json");
    (void)config;
  } catch (const sfd::Error&) {
  }
  return 0;
}
