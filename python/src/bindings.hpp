#pragma once
/// \file bindings.hpp
/// The parts of the native module sfd._sfd, one per source file.

#include <nanobind/nanobind.h>

namespace sfd::python {

void bind_analysis(nanobind::module_& m);    ///< bind_analysis.cpp: model, indices, residuals, alarms
void bind_simulation(nanobind::module_& m);  ///< bind_simulation.cpp: configurations, runs, Monte Carlo
void bind_design(nanobind::module_& m);      ///< bind_design.cpp: the gain design

}  // namespace sfd::python
