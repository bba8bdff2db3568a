/// @file
/// Deployable observer configs (`hosmo-observer/1`): the model embedded, the
/// observer's gains, filters, thresholds, and provenance.
#pragma once

#include <string>
#include <vector>

#include "hosmo/core/diagnoser.hpp"
#include "hosmo/io/model.hpp"

namespace hosmo {

/// Where a config came from (written, not needed by the runtime).
struct ObserverProvenance {
  std::string tool_version;
  std::string model_file, model_sha256;
  std::string rule;                     ///< how gains and thresholds were chosen
  double threshold_margin = 0.0;        ///< calibration: T_i = margin × peak fault-free |Δτ̂_i|
  std::vector<FileDigest> calibration;  ///< fault-free logs the thresholds came from
};

/// Writes atomically; refuses to overwrite any of `inputs`.
void save_observer(const std::string& path, const ObserverConfig& config,
                   const ObserverProvenance& provenance, const std::vector<std::string>& inputs);

/// Loads and validates (ObserverConfig::is_valid): a config of another format
/// version, a missing or negative gain, a threshold count that does not match
/// the joints are errors naming the file, line and field.
ObserverConfig load_observer(const std::string& path);

}  // namespace hosmo
