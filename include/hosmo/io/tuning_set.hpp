/// @file
/// Reader of tuning sets (`hosmo-tuning/1`) into the plain structs of
/// hosmo/tune/tuning_set.hpp.
#pragma once

#include <string>

#include "hosmo/tune/tuning_set.hpp"

namespace hosmo {

/// Loads and validates a set; scenario files are resolved relative to it.
/// Errors (file, line, field, rule): a fault on a joint the robot lacks,
/// bounds with lower above upper, onsets too late for the run's duration,
/// groups of different robots, and the like.
TuningSet load_tuning_set(const std::string& path);

}  // namespace hosmo
