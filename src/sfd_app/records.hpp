#pragma once
/// \file records.hpp
/// What the tools write as JSON about a design: matrices as arrays of rows,
/// certified band extrema, and the error dynamics in the form
/// python-control reads: control.ss(A, [Bd, Bf], C, [Dd, Df], dt). The gains
/// file's own writer is beside its reader, in config.hpp.

#include <nlohmann/json.hpp>

#include "sfd/band_extremum.hpp"
#include "sfd/error_dynamics.hpp"
#include "sfd/types.hpp"

namespace sfd::app {

nlohmann::json rows(const MatrixXd& M);

/// {"value", "omega", "certified"}; a non-finite value is null with its status.
nlohmann::json extremum_record(const BandExtremum& e);

/// {"A", "Bd", "Bf", "C", "Dd", "Df", "dt"}: r = C ξ + Dd d* + Df f, ξ+ = A ξ + Bd d* + Bf f.
nlohmann::json error_dynamics_record(const ErrorDynamics<double>& e, double sample_time);

}  // namespace sfd::app
