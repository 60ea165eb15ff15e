#include "sfd_app/progress.hpp"

#include <cstdio>

#include <unistd.h>

namespace sfd::app {

Progress::Progress(std::string tool, bool quiet)
    : tool_(std::move(tool)), quiet_(quiet), terminal_(isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()), last_(start_) {}

Progress::~Progress() { finish(); }

void Progress::update(const std::string& text, double fraction_done) {
  if (quiet_) return;
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const auto interval = terminal_ ? std::chrono::milliseconds(250) : std::chrono::milliseconds(10000);
  if (elapsed < 1.0 || now - last_ < interval) return;
  last_ = now;
  char time[96];
  if (fraction_done > 0 && fraction_done < 1)
    std::snprintf(time, sizeof time, ", %.1f s, about %.0f s left", elapsed, elapsed * (1 - fraction_done) / fraction_done);
  else
    std::snprintf(time, sizeof time, ", %.1f s", elapsed);
  std::fprintf(stderr, "%s%s: %s%s%s", terminal_ ? "\r" : "", tool_.c_str(), text.c_str(), time, terminal_ ? " " : "\n");
  std::fflush(stderr);
  open_ = terminal_;
}

void Progress::finish() {
  if (open_) std::fputc('\n', stderr);
  open_ = false;
}

}  // namespace sfd::app
