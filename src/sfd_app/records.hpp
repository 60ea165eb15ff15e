#pragma once
/// \file records.hpp
/// What the tools write as JSON about a design: matrices as arrays of rows,
/// certified band extrema, and the error dynamics in the form
/// python-control reads: control.ss(A, [Bd, Bf], C, [Dd, Df], dt).

#include <nlohmann/json.hpp>

#include "sfd/band_extremum.hpp"
#include "sfd/error_dynamics.hpp"
#include "sfd/types.hpp"
#include "sfd_app/config.hpp"

namespace sfd::app {

nlohmann::json rows(const MatrixXd& M);

/// {"value", "omega", "certified"}; a non-finite value is null with its status.
nlohmann::json extremum_record(const BandExtremum& e);

/// {"A", "Bd", "Bf", "C", "Dd", "Df", "dt"}: r = C ξ + Dd d* + Df f, ξ+ = A ξ + Bd d* + Bf f.
nlohmann::json error_dynamics_record(const ErrorDynamics<double>& e, double sample_time);

/// The part of a gains file every writer gives (parse_gains_json reads it back):
/// K1 … K4, the fingerprint of the plant they were designed for, and their error
/// dynamics. sfd-design adds its design records beside them.
nlohmann::json gains_record(const DynamicGains& gains, const Plant& plant, double sample_time);

}  // namespace sfd::app
