#pragma once
/// \file embedded_header.hpp
/// A designed observer as a self-contained C++ header for firmware: the base-zone
/// model (Al, B, C), the gains (K1…K4) and the model's free directions (V, W) as
/// constexpr row-major arrays.

#include <string>

#include "config.hpp"

namespace sfd::app {

struct EmbeddedHeaderOptions {
  std::string name_space = "sfd_observer";  ///< C++ namespace of the arrays
  bool single_precision = true;             ///< float (default) or double arrays
  std::string origin;                       ///< one line saying where the gains came from
  /// The configuration's output_scales: written as `output_scale` (the firmware
  /// divides each measured output by it) unless all are 1.
  Eigen::VectorXd output_scales;
};

/// A C++ literal that reads back exactly: float (rounded once, 9 digits, "f") or
/// double (17 digits), always with a point or an exponent.
std::string cpp_literal(double x, bool single);

struct EmbeddedHeader {
  std::string text;
  Eigen::Index free_directions = 0;  ///< drifting states the header re-centres (V's columns)
  std::string note;                  ///< why it re-centres none although the model drifts; else empty
};

/// The header. Throws sfd::Error if the gains do not fit the plant, an entry
/// is not finite, does not fit in float, or the namespace is not an identifier.
EmbeddedHeader embedded_observer_header(const Plant& plant, double sample_time, const DynamicGains& gains,
                                        const EmbeddedHeaderOptions& options);

}  // namespace sfd::app
