/// @file
/// Optimal excitation trajectories (Swevers et al.): a finite Fourier series
/// per joint that starts and ends at rest, with coefficients chosen by NLopt
/// to minimise the condition number of Φ (or maximise log det ΦᵀΦ) under
/// position, velocity, acceleration and torque limits.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "hosmo/core/robot.hpp"
#include "hosmo/core/trajectory.hpp"

namespace hosmo {

struct ExcitationOptions {
  enum class Criterion { condition, log_det };
  int harmonics = 5;                   ///< N_i per joint (≥ 2: one is spent on rest at t = 0)
  double base_frequency = 0.1;         ///< ω_f/2π (Hz); the period is 1/base_frequency
  Eigen::VectorXd q0;                  ///< centre of motion (rad); default 0
  Eigen::VectorXd position_range;      ///< max |q − q0| (rad); default 1.0
  Eigen::VectorXd velocity_limit;      ///< max |q̇| (rad/s); default 1.5
  Eigen::VectorXd acceleration_limit;  ///< max |q̈| (rad/s²); default 5
  bool torque_limits = true;  ///< keep |τ| of the nominal model within 90% of the robot's limits
  Criterion criterion = Criterion::condition;
  RegressorExtras extras;      ///< columns the excitation must make identifiable
  int samples = 200;           ///< grid points over one period for Φ and the limits
  int max_evaluations = 3000;  ///< NLopt evaluations (global then local)
  std::uint64_t seed = 1;
};

struct ExcitationResult {
  TrajectorySpec trajectory;    ///< kind fourier, ready for a scenario
  double condition_number = 0;  ///< of the column-scaled Φ over one period
  double log_det = 0;           ///< log det of ΦᵀΦ (column-scaled)
  double max_violation = 0;     ///< worst relative excess over a limit (≤ 0: feasible)
  int worst_joint = 0;          ///< the joint (0-based) of max_violation
  int worst_limit = 0;  ///< its limit: 0 position range, 1 velocity, 2 acceleration, 3 torque
  int evaluations = 0;
  /// Per joint, the largest |q − q0| over the period as a fraction of its
  /// position range (1: the range is used to its end).
  Eigen::VectorXd range_used;
};

/// Designs the excitation.  Deterministic for a seed.
ExcitationResult design_excitation(const RobotDescription& robot, const ExcitationOptions& options);

/// Criterion values of a given Fourier trajectory (for reports and tests).
ExcitationResult evaluate_excitation(const RobotDescription& robot, const TrajectorySpec& traj,
                                     const ExcitationOptions& options);

}  // namespace hosmo
