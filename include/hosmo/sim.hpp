/// @file
/// Umbrella header of the hosmo::sim component: every public header of it.
#pragma once

#include "hosmo/sim/scenario.hpp"
#include "hosmo/sim/simulator.hpp"
