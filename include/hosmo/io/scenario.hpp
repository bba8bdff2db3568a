/// @file
/// Loader of scenario files (`hosmo-scenario/1`, configs/scenarios/).
#pragma once

#include <string>

#include "hosmo/sim/scenario.hpp"

namespace hosmo {

/// Loads and validates a scenario; the robot file it names is resolved
/// relative to the scenario file's folder.  Throws InputError (file, line,
/// field, rule) for missing, misspelled or mistyped keys, sizes that do not
/// match the robot, a fault on a joint that does not exist, and the like.
Scenario load_scenario(const std::string& path);

}  // namespace hosmo
