/// @file
/// Closed-loop simulation of a scenario: truth plant with mismatch, computed-
/// torque controller on the nominal model, sensors, and actuator faults.
#pragma once

#include <Eigen/Core>
#include <functional>

#include "hosmo/sim/scenario.hpp"

namespace hosmo {

/// A simulated run, one column per sample (n × samples matrices).
struct SimulationResult {
  int joints = 0;
  double sample_time = 0.001;
  Eigen::VectorXd t;            ///< sample instants t_k = k·h (s)
  Eigen::MatrixXd q;            ///< measured (quantised) joint positions (rad)
  Eigen::MatrixXd q_true;       ///< true joint positions (rad)
  Eigen::MatrixXd dq;           ///< true joint velocities at t_k (rad/s)
  Eigen::MatrixXd ddq;          ///< true accelerations over [t_k, t_k+h) start (rad/s²)
  Eigen::MatrixXd tau;          ///< logged torque: the command after saturation and D/A
                                ///< (plus w when the noise site is `measurement`) (N·m)
  Eigen::MatrixXd fault;        ///< Δτ: applied − commanded, without noise (N·m)
  Eigen::MatrixXd tau_applied;  ///< τ̄ = τ + Δτ (+ w on `input`) (N·m), held over the period
  Eigen::VectorXd plant_theta;  ///< θ of the truth plant (robot's extras order)
  Eigen::VectorXd plant_coulomb;  ///< truth Coulomb friction (N·m)
};

/// Reference trajectory sampled at t (q_r, q̇_r, q̈_r).
void evaluate_reference(const TrajectorySpec& traj, int joints, double t, Eigen::VectorXd& q,
                        Eigen::VectorXd& dq, Eigen::VectorXd& ddq);

/// Fault torque on every joint at time t for commanded torque τ; `stuck`
/// holds, per fault, the commanded torque at its onset (NaN before it).
Eigen::VectorXd evaluate_faults(const std::vector<FaultSpec>& faults, double t,
                                const Eigen::VectorXd& tau, std::vector<double>& stuck);

/// Runs the scenario.  `progress(k, total)` is called now and then, if given.
/// Deterministic: the same scenario (and seed) gives bit-identical output.
SimulationResult simulate(const Scenario& scenario,
                          const std::function<void(long, long)>& progress = {});

}  // namespace hosmo
