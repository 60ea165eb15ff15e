#pragma once
/// \file sfd.hpp
/// Convenience umbrella: every core header (no NLopt). Each header also stands alone.

#include "alarms.hpp"
#include "backlash.hpp"
#include "error.hpp"
#include "error_dynamics.hpp"
#include "noise.hpp"
#include "observer.hpp"
#include "paper_example.hpp"
#include "plant.hpp"
#include "plant_simulator.hpp"
#include "stability.hpp"
#include "types.hpp"
#include "zero_assignment.hpp"
