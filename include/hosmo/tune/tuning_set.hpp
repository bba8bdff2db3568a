/// @file
/// The tuner's inputs as plain data: a tuning set (`hosmo-tuning/1`,
/// configs/tuning/) names the fault-injected and fault-free closed-loop runs
/// the tuner optimises the observer against, the runs it holds out, the
/// objective's weights and the decision variables' bounds (docs/tuning.md).
/// Its reader is in hosmo_io (hosmo/io/tuning_set.hpp).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "hosmo/core/records.hpp"
#include "hosmo/sim/scenario.hpp"

namespace hosmo {

/// A fault shape that the set injects on each of `joints`, one run each.
struct FaultTemplate {
  FaultSpec::Kind kind = FaultSpec::Kind::abrupt;
  std::vector<int> joints;    ///< zero-based; every joint by default
  Eigen::VectorXd magnitude;  ///< per joint: fraction of the torque limit (of τ for loss of
                              ///< effectiveness)
  double frequency = 1.0, phase = 0.0, ramp_time = 0.5, period = 0.5, duty = 0.5;
  /// s; 0: none.  A detection of one of these faults later than this adds
  /// P·min(1, (delay − deadline)/deadline) to J (docs/tuning.md, Objective).
  double deadline = 0;
};

/// One group of runs: a base scenario (robot, trajectory, controller,
/// sensors, unmodelled plant terms), repeated for every seed.
struct RunGroup {
  std::string scenario_file;
  Scenario base;  ///< of the fault-injected runs
  /// Of the fault-free runs (default: `base`).  A motion of its own makes the
  /// thresholds, calibrated on these runs, face another motion in the fault
  /// runs, as a deployed config does.
  std::string calibration_file;
  Scenario calibration;
  std::vector<std::uint64_t> seeds;  ///< each: a plant draw and its own noise
  std::vector<double> onsets;        ///< s; run r uses onsets[r % size]
  int fault_free = 1;                ///< fault-free runs per seed
  /// Plant terms the model does not have, added to every run of the group on
  /// top of the draw around the model (a hold-out of plants that differ from
  /// the tuning model: docs/tuning.md).  Unlike the base scenario's Coulomb
  /// guess they apply whatever extras the model has.
  double mismatch_payload = 0;       ///< kg at the tip
  Eigen::VectorXd mismatch_coulomb;  ///< N·m per joint (empty: none)
};

/// Objective weights (docs/tuning.md, Objective).
struct ObjectiveWeights {
  double penalty = 1000.0;     ///< per false alarm, missed or non-isolated event (ms equivalent)
  double nrmse_weight = 1.0;   ///< ms of detection delay worth 1 % of NRMSE
  double tail_fraction = 0.2;  ///< worst fraction of event scores in the tail mean
  double tail_weight = 0.5;    ///< J = P·V + (1 − w)·mean + w·tail mean
  /// Robustness of the thresholds: on every run, |Δτ̂_i| / T_i outside the
  /// fault windows must stay below this; each run above it adds
  /// 10·P·(ratio − clearance) to J.
  double clearance = 0.9;
};

/// Box bounds of the decision variables that are not fixed by theory alone.
struct TuningBounds {
  double margin_lo = 1.1, margin_hi = 3.0;  ///< T_i = margin_i × peak fault-free |Δτ̂_i|
  double p_lo = 0.0, p_hi = 0.1;            ///< eq. (16) time constant (s)
  double a_lo = 0.0, a_hi = 0.19;           ///< eq. (18) coefficient, < 0.2
  int debounce_lo = 1, debounce_hi = 20;    ///< samples
  double gain_scale_lo = 0.1, gain_scale_hi = 10.0;  ///< observer gains × the rule's
};

struct TuningSet {
  std::string source, name;
  double covariance_scale = 1.0;  ///< plant θ ~ N(θ̂, scale² Cov θ̂)
  double fault_duration = 1.5;    ///< s
  std::vector<FaultTemplate> faults;
  RunGroup tuning, holdout;
  ObjectiveWeights objective;
  TuningBounds bounds;
  EvaluationOptions scoring;
};

}  // namespace hosmo
