#pragma once
/// \file exit_code.hpp
/// What the exit status of every tool means (the table in docs/architecture.md).

namespace sfd::app {

enum class ExitCode : int {
  Done = 0,
  BadInput = 1,        ///< a file or value that cannot be used; the message says which
  BadCommandLine = 2,  ///< the command line does not parse
  Unexpected = 3,      ///< an internal failure: please report it
  NoDesign = 4,        ///< sfd-design found no feasible design
  OutOfTime = 5,       ///< sfd-design stopped at --max-time; the best design so far is written
};

constexpr int status(ExitCode c) { return static_cast<int>(c); }

/// The shell's status for a run that a signal ended: 130 for SIGINT, 143 for SIGTERM.
constexpr int signal_status(int signal) { return 128 + signal; }

}  // namespace sfd::app
