#pragma once
/// \file py_config.hpp
/// The configuration object of the Python package.

#include <string>
#include <vector>

#include "sfd_app/config.hpp"
#include "sfd_app/summary.hpp"

namespace sfd::python {

/// A configuration and what was changed on it from Python, for the fingerprint
/// that decides which Monte Carlo shards merge.
struct PyConfig {
  sfd::app::Config c;
  std::string text;                   ///< the JSON it was read from
  std::vector<std::string> disabled;  ///< disturbances switched off

  /// sfd-simulate's for the same setup, however it was loaded (file or dict) or written.
  std::string setup_fingerprint() const { return sfd::app::setup_fingerprint(c, text, disabled); }
};

}  // namespace sfd::python
