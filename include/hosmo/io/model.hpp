/// @file
/// Identified model files (`hosmo-model/1`): θ with its covariance, the
/// robot it was identified for, the noise, and how it was obtained.
#pragma once

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

#include "hosmo/core/model.hpp"
#include "hosmo/core/robot.hpp"

namespace hosmo {

/// Writes atomically; refuses to overwrite any of `inputs`.
void save_model(const std::string& path, const ModelFile& model,
                const std::vector<std::string>& inputs);

/// Loads and validates a model file (format, sizes, covariance shape).
ModelFile load_model(const std::string& path);

/// SHA-256 of a file as 64 hex digits (OpenSSL); "-" gives "stdin".
std::string sha256_file(const std::string& path);
/// SHA-256 of bytes as 64 hex digits.
std::string sha256_text(std::string_view text);

}  // namespace hosmo
