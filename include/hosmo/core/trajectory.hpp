/// @file
/// Reference trajectories q_r(t) with q̇_r and q̈_r: Swevers' finite Fourier
/// series, rest-to-rest quintic segments, and sampled positions.  Plain data
/// and one evaluation, shared by the simulator (the controller's reference)
/// and identification (excitation design).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace hosmo {

/// Reference trajectory q_r(t) with q̇_r, q̈_r.
struct TrajectorySpec {
  enum class Kind { fourier, quintic, csv };
  Kind kind = Kind::fourier;
  // fourier (Swevers): q_i = q0_i + Σ_l a_il/(ω l) sin(ω l t) − b_il/(ω l) cos(ω l t)
  double base_frequency = 0.1;  ///< ω_f / 2π (Hz)
  Eigen::VectorXd q0;           ///< offsets (rad)
  Eigen::MatrixXd a, b;         ///< n × harmonics (rad/s)
  // quintic: rest-to-rest segments through waypoints at the given times
  std::vector<double> times;               ///< strictly increasing, first 0
  std::vector<Eigen::VectorXd> waypoints;  ///< one per time
  // csv: columns t, q1..qn (dq, ddq by central differences when absent)
  std::string file;
};

/// Reference trajectory sampled at t (q_r, q̇_r, q̈_r).
void evaluate_reference(const TrajectorySpec& traj, int joints, double t, Eigen::VectorXd& q,
                        Eigen::VectorXd& dq, Eigen::VectorXd& ddq);

}  // namespace hosmo
