#pragma once
/// \file progress.hpp
/// Progress of long work on stderr: one line rewritten in place on a terminal,
/// plain lines now and then into a log file (no carriage returns there).

#include <chrono>
#include <string>

namespace sfd::app {

class Progress {
 public:
  /// `tool` prefixes every line; nothing is shown in the first second or when `quiet`.
  Progress(std::string tool, bool quiet);
  ~Progress();  ///< ends a line left open on a terminal
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// Shows `text` if enough time has passed since the last line (0.25 s on a
  /// terminal, 10 s otherwise), followed by the elapsed time and, when
  /// `fraction_done` is in (0, 1), an estimate of the time left.
  void update(const std::string& text, double fraction_done = -1);
  /// Ends the open line, if any (before printing anything else to stderr).
  void finish();

 private:
  std::string tool_;
  bool quiet_, terminal_, open_ = false;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace sfd::app
