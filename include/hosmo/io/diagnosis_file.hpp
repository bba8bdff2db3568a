/// @file
/// The diagnosis CSV (`hosmo-diagnosis/1`, observe's output) read into the
/// plain Diagnosis record.
#pragma once

#include <string>
#include <string_view>

#include "hosmo/core/records.hpp"

namespace hosmo {

/// Reads a diagnosis CSV (observe's output: t, alarm1..n of 0/1,
/// fault_est1..n); errors name the file, the line and the column.
Diagnosis read_diagnosis(const std::string& path);

/// The same from text already in memory (`source` names it in messages).
Diagnosis parse_diagnosis(std::string_view text, const std::string& source);

}  // namespace hosmo
