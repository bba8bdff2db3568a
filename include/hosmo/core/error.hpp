/// @file
/// The one exception type of hosmo for bad input, in core so that every layer
/// may throw it without including io (files, command line, library calls).
#pragma once

#include <stdexcept>
#include <string>

namespace hosmo {

/// Bad input: a message that names the file, the line, the field and the rule
/// broken.  The command line maps it to exit code 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;

  /// "FILE:LINE: field 'FIELD': RULE" (LINE ≤ 0 and an empty FIELD are left out).
  static InputError at(const std::string& file, long line, const std::string& field,
                       const std::string& rule) {
    std::string m;
    m.append(file);
    if (line > 0) m.append(":").append(std::to_string(line));
    m.append(": ");
    if (!field.empty()) m.append("field '").append(field).append("': ");
    m.append(rule);
    return InputError(m);
  }
};

}  // namespace hosmo
