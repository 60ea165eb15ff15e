#pragma once
/// \file py_config.hpp
/// The configuration object of the Python package.

#include <string>
#include <vector>

#include "sfd_app/config.hpp"
#include "sfd_app/fingerprint.hpp"

namespace sfd::python {

/// A configuration and what was changed on it from Python, for the fingerprint
/// that decides which Monte Carlo shards merge.
struct PyConfig {
  sfd::app::Config c;
  std::string text;                   ///< the JSON it was read from
  std::vector<std::string> disabled;  ///< disturbances switched off
  std::string observers;              ///< gains set from Python, as text

  std::string setup_fingerprint() const {
    // The same text as sfd-simulate hashes for the same file and options.
    std::string options =
        "rms_window " + std::to_string(c.rms_window) + "\nrecovery " + std::to_string(c.recovery) + "\n";
    for (const auto& name : disabled) options += "off " + name + "\n";
    return sfd::app::fingerprint(text + '\0' + options + observers);
  }
};

}  // namespace sfd::python
