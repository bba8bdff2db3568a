/// @file
/// Preprocessing of identification logs: resampling onto a uniform grid,
/// zero-phase Butterworth filtering, velocities and accelerations by central
/// differences, decimation and trimming of the filter's edges.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "hosmo/core/records.hpp"

namespace hosmo {

/// How a log is turned into (q, q̇, q̈, τ) samples for the regressor.
struct PreprocessOptions {
  double cutoff_hz = 0.0;     ///< Butterworth cut-off; 0 = automatic (min(5 Hz, fs/10))
  int order = 4;              ///< Butterworth order (applied forward and backward)
  int decimate = 0;           ///< keep every k-th sample; 0 = automatic (rate ≈ 10·cut-off)
  double trim_s = -1.0;       ///< seconds dropped at each end; < 0 = automatic (3/cut-off)
  bool filter_torque = true;  ///< filter τ with the same filter as q (parallel filtering)
  /// The logged τ_k is a command held over [t_k, t_k+1) (zero-order hold), so
  /// it stands for the torque at t_k + h/2: use (τ_{k−1} + τ_k)/2 at t_k.
  /// Without this a half-sample delay biases θ (by ω·h/2, about 0.3% here).
  /// Turn off for torques that are sampled measurements.
  bool torque_held = true;
  bool use_logged_velocity = false;   ///< use dq columns (filtered) instead of differentiating q
  double irregular_tolerance = 0.02;  ///< max |Δt − median Δt|/median before resampling
  /// Periodic excitation (Swevers): > 0 averages the log over whole periods of
  /// this length (s) and estimates the torque noise from the spread between
  /// them; filtering and differentiation then wrap around the period.
  double period_s = 0.0;
  int skip_periods = 0;  ///< periods dropped at the start (transient)
};

/// A preprocessed log: uniform samples of q, q̇, q̈, τ (n × m).
struct PreprocessedLog {
  std::string source;
  double dt = 0.0;         ///< sample step after decimation (s)
  double cutoff_hz = 0.0;  ///< the filter used
  int decimate = 1;
  bool resampled = false;  ///< the input was irregular and was resampled
  Eigen::VectorXd t;
  Eigen::MatrixXd q, dq, ddq, tau;
  int periods = 0;  ///< periods averaged (0: not periodic)
  /// Covariance of (q, q̇, q̈) after this preprocessing per unit variance of
  /// white noise on the logged q (from the chain's impulse response; divided
  /// by the period count when averaged).  Used by errors-in-variables ML.
  Eigen::Matrix3d derivative_noise_gain = Eigen::Matrix3d::Zero();
  Eigen::VectorXd position_noise_variance;  ///< per joint, from the spread between periods (rad²)
  Eigen::VectorXd
      noise_variance;  ///< per joint, from the spread between periods (N²m²), if averaged
  [[nodiscard]] long samples() const { return t.size(); }
};

/// Covariance of (filtered q, central-difference q̇, q̈) per unit-variance
/// white noise through a zero-phase Butterworth and central differences at step h.
Eigen::Matrix3d derivative_noise_gain(int order, double cutoff_hz, double h);

/// The log's median time step against the robot file's `sample_time` (s):
/// throws InputError (naming the log, its first sample's line and `t`) when
/// they differ by more than 50× either way, which is a unit error (stamps in
/// ms, µs, ns or sample numbers), and returns a warning when they differ by
/// more than 25 % (identification then uses the log's own step); "" otherwise.
/// A sample_time ≤ 0 or a log of fewer than two samples is not checked.
std::string check_log_rate(const JointLog& log, double sample_time);

/// The log's joint angles against the robot file's position limits [lo, hi]
/// (after the joint convention): one warning per joint whose angles leave
/// the limits by more than 10 % of their range, which is a unit or zero
/// error (degrees, a wrong joint_convention offset) or a wrong column, not a
/// motion the arm can make.  Joints without finite limits are not checked.
std::vector<std::string> check_log_positions(const JointLog& log, const Eigen::VectorXd& lo,
                                             const Eigen::VectorXd& hi);

/// Preprocesses one log.  Throws InputError (naming the log) when the cut-off
/// is not below Nyquist or the log is too short for the filter and the trim.
PreprocessedLog preprocess(const JointLog& log, const PreprocessOptions& options);

}  // namespace hosmo
