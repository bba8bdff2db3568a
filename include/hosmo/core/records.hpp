/// @file
/// Plain per-sample records that several layers share: a joint-space log in
/// this project's convention, a diagnosis (observe's output) and the scoring
/// rules of a diagnosis.  Eigen and std only.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace hosmo {

/// A log in this project's convention (SI units, q = 0 along +x).
struct JointLog {
  std::string source;
  Eigen::VectorXd t;      ///< s, strictly increasing
  Eigen::MatrixXd q;      ///< n × samples (rad)
  Eigen::MatrixXd tau;    ///< commanded torque (N·m)
  Eigen::MatrixXd dq;     ///< empty when the log has none
  Eigen::MatrixXd ddq;    ///< empty when the log has none
  Eigen::MatrixXd fault;  ///< true Δτ, empty when the log has none
  long first_line = 2;    ///< file line of sample 0 (for messages)
  /// Controller periods from the previous sample to this one, per sample
  /// (steps[0] = 0), for a log with lost samples (robot sensors.stamps:
  /// jittered); empty when every sample is one period after the last.
  /// The observer replays a gap of g periods as g steps, the g − 1 missing
  /// samples interpolated linearly between their neighbours.
  std::vector<int> steps;
  [[nodiscard]] long samples() const { return t.size(); }
};

/// Δτ̂ and alarms per sample (n × samples).
struct Diagnosis {
  Eigen::VectorXd t;
  Eigen::MatrixXd fault_estimate;
  Eigen::MatrixXi alarm;
  long diverged_at =
      -1;  ///< first sample whose step reported `diverged` (the observer is reset there)
  /// The log it was observed on, as the diagnosis file names it ("-" for a
  /// stream); empty when not known (a replay inside tuning, on the log's own
  /// stamps).  evaluate asks for a truth log of the same samples, and when
  /// a log is named, of the same stamps.
  std::string log;
};

/// The observer's start-up transient (s): it starts from rest, so alarms in
/// its first second say nothing about faults.  The one value that
/// `evaluate` (warm-up), `export`/`tune` (threshold calibration), `observe`
/// (which onsets it reports as start-up) and the control-loop example use.
inline constexpr double kStartupTransient = 1.0;

/// Scoring rules (ARCHITECTURE.md, Diagnosis metrics).
struct EvaluationOptions {
  double warmup = kStartupTransient;  ///< s not scored at the start
  double settle = 0.2;                ///< s after onset before the estimate is scored
  double recovery = 0.2;              ///< s after a fault's end where its joint may still alarm
  double cross_window = 0.1;  ///< s after another joint's onset or end counted as cross-alarm
};

}  // namespace hosmo
