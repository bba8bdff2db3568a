/// @file
/// Deployable observer configs (`hosmo-observer/1`): the model embedded, the
/// observer's gains, filters, thresholds, and provenance.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "hosmo/core/diagnoser.hpp"
#include "hosmo/io/model.hpp"

namespace hosmo {

/// Diagnosis figures of a config on a set of runs (tuning provenance).
struct TuningMetrics {
  double objective = 0;
  int runs = 0, events = 0, false_alarms = 0, missed = 0, not_isolated = 0, diverged = 0;
  /// Events detected after their deadline; < 0: the set has no deadline (not written).
  int late = -1;
  double mean_delay = 0, max_delay = 0, mean_nrmse = 0;  ///< s, s, fraction
};

/// How `tune` chose the config.
struct TuningProvenance {
  bool present = false;
  std::string scenario_set, scenario_set_sha256, set_name;
  std::vector<FileDigest> scenario_files;  ///< the base scenarios the set names
  std::uint64_t seed = 0;
  std::string algorithm;
  int evaluations = 0;
  Eigen::VectorXd threshold_margin;  ///< T_i = margin_i × peak fault-free |Δτ̂_i|
  TuningMetrics start_tuning, best_tuning, start_holdout, best_holdout;
  /// tune --also-local: the local search's optimum from the start alone
  /// (written as local_tuning and local_holdout).
  bool has_local = false;
  TuningMetrics local_tuning, local_holdout;
  /// The config written: "optimum", or "start" when the optimum scored
  /// worse than the start on the hold-out runs (or no evaluation ran), or
  /// "local" when --also-local's optimum scored below both there.
  std::string chosen = "optimum";
  /// Empty for a search that ran its budget; else how it was stopped early
  /// ("by signal 2 (Interrupt) after 137 of 800 evaluations").
  std::string stopped;
};

/// Where a config came from (written, not needed by the runtime).
struct ObserverProvenance {
  std::string tool_version;
  std::string model_file, model_sha256;
  std::string rule;                     ///< how gains and thresholds were chosen
  double threshold_margin = 0.0;        ///< calibration: T_i = margin × peak fault-free |Δτ̂_i|
  std::vector<FileDigest> calibration;  ///< fault-free logs the thresholds came from
  TuningProvenance tuning;
};

/// Writes atomically; refuses to overwrite any of `inputs`.
void save_observer(const std::string& path, const ObserverConfig& config,
                   const ObserverProvenance& provenance, const std::vector<std::string>& inputs);

/// Loads and validates (ObserverConfig::is_valid): a config of another format
/// version, a missing or negative gain, a threshold count that does not match
/// the joints are errors naming the file, line and field.
ObserverConfig load_observer(const std::string& path);

}  // namespace hosmo
