#pragma once
/// \file fingerprint.hpp
/// Short digests that tell files and plants apart (FNV-1a, 64 bits; no security).

#include <string>

#include "sfd_app/config.hpp"

namespace sfd::app {

/// 16 hex digits of `text`.
std::string fingerprint(const std::string& text);

/// Of what an observer's gains depend on: the nominal model (Al, B, C) and T,
/// each entry to 17 significant digits. A gains file carries it, so gains are
/// never run on a plant they were not designed for without a word.
std::string plant_fingerprint(const Plant& plant, double sample_time);

/// Of an observer's gains K1 … K4, each entry to 17 significant digits: a
/// threshold calibrated for one observer is refused for another.
std::string gains_fingerprint(const DynamicGains& gains);

}  // namespace sfd::app
