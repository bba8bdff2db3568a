/// @file
/// Loader of scenario files (`hosmo-scenario/1`, configs/scenarios/).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "hosmo/sim/scenario.hpp"

namespace hosmo {

/// Loads and validates a scenario; the robot file it names is resolved
/// relative to the scenario file's folder.  Throws InputError (file, line,
/// field, rule) for missing, misspelled or mistyped keys, sizes that do not
/// match the robot, a fault on a joint that does not exist, and the like.
Scenario load_scenario(const std::string& path);

/// Writes a trajectory file (`hosmo-trajectory/1`): `trajectory:` holds a
/// Fourier block that a scenario uses with `trajectory: {kind: file, file: F}`.
/// `info` adds key/value lines (criterion, condition number, ...).
void save_trajectory(const std::string& path, const TrajectorySpec& trajectory,
                     const std::vector<std::pair<std::string, std::string>>& info,
                     const std::vector<std::string>& inputs);

}  // namespace hosmo
