/// @file
/// Loader and validation of robot description files (`hosmo-robot/1`,
/// configs/robots/).
#pragma once

#include <functional>

#include <string>
#include <vector>

#include "hosmo/core/robot.hpp"

namespace hosmo {

/// Loads and validates a robot file.  Throws InputError naming file, line,
/// field and rule: missing or unknown keys, wrong types, sizes that do not
/// match the joint count, non-positive lengths, negative masses, or
/// parameters whose B(q) is not positive definite.
RobotDescription load_robot(const std::string& path);

/// Validates a robot description built in code (same rules as load_robot).
/// `line_of`, when given, maps a dotted field name to its line in the file.
void validate_robot(const RobotDescription& robot,
                    const std::function<long(const std::string&)>& line_of = {});

/// Parses "coulomb,armature,offset" (any subset, comma separated).
RegressorExtras parse_extras(const std::vector<std::string>& names, const std::string& where);

}  // namespace hosmo
