/// @file
/// Scenario description for the closed-loop simulator: robot, plant mismatch,
/// reference trajectory, controller, sensors and actuator faults.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "hosmo/core/robot.hpp"
#include "hosmo/core/trajectory.hpp"

namespace hosmo {

/// One actuator fault Δτ on one joint (paper §II: τ̄ = τ + Δτ).
struct FaultSpec {
  enum class Kind {
    abrupt,                 ///< Δτ = magnitude on [start, end)
    sinusoidal,             ///< Δτ = magnitude · sin(2π·frequency·(t − start) + phase)
    ramp,                   ///< incipient: Δτ = magnitude · min(1, (t − start)/ramp_time)
    intermittent,           ///< Δτ = magnitude during the first duty·period of every period
    loss_of_effectiveness,  ///< Δτ = −magnitude · τ (magnitude is a fraction in [0, 1])
    stuck  ///< τ̄ frozen at the commanded value at onset: Δτ = τ(start) − τ
  };
  Kind kind = Kind::abrupt;
  int joint = 0;  ///< zero-based joint index
  double start = 0.0;
  double end = std::numeric_limits<double>::infinity();
  double magnitude = 0.0;  ///< N·m (fraction for loss_of_effectiveness)
  double frequency = 1.0;  ///< Hz (sinusoidal)
  double phase = 0.0;      ///< rad (sinusoidal)
  double ramp_time = 1.0;  ///< s (ramp)
  double period = 1.0;     ///< s (intermittent)
  double duty = 0.5;       ///< fraction on (intermittent)
};

/// Computed-torque controller on the nominal model, PD outer loop, optional
/// sub-optimal second-order sliding-mode term (paper §V-C).
struct ControllerSpec {
  Eigen::VectorXd kp;          ///< 1/s², per joint
  Eigen::VectorXd kd;          ///< 1/s, per joint
  bool sliding_mode = false;   ///< add the sub-optimal SOSM acceleration term
  Eigen::VectorXd sm_gain;     ///< V_M (rad/s³), per joint
  Eigen::VectorXd sm_surface;  ///< c in σ = ė + c e (1/s), per joint
  double sm_alpha_star = 0.6;  ///< α* of Bartolini's law, in (0, 1]
};

/// Truth plant: the robot's nominal model plus optional mismatch.
struct PlantSpec {
  double relative_std = 0.0;     ///< θ_i ← θ_i (1 + relative_std · N(0,1))
  bool sample_variance = false;  ///< θ_i ← θ_i + sqrt(Var θ_i) · N(0,1) (robot variances)
  /// θ ← θ + S ξ with S Sᵀ = covariance, ξ ~ N(0, I): a draw from an identified
  /// model's full covariance (tuning).  Empty = off; else p × p, symmetric PSD.
  Eigen::MatrixXd covariance;
  Eigen::VectorXd coulomb;         ///< unmodelled Coulomb friction F_c (N·m), per joint
  double payload = 0.0;            ///< point mass at the tip of the last link (kg)
  Eigen::VectorXd initial_offset;  ///< q(0) − q_r(0) (rad)
  /// Seed of the parameter draw; 0 = from the scenario seed.  Scenarios that
  /// share it (and the rest of `plant`) simulate the same physical robot.
  std::uint64_t seed = 0;
};

/// Sensors and actuators.
struct SensorSpec {
  bool quantize_position = true;       ///< robot resolver_bits on the motor, through the reducer
  bool quantize_torque = true;         ///< robot dac_bits over ±torque_limit
  bool saturate = true;                ///< clip the command to the torque limits
  double position_noise_std = 0.0;     ///< white noise on the measured joint positions (rad)
  double torque_noise_variance = 1.0;  ///< variance of the torque noise w (N²m², paper §VI)
  /// Where w enters.  `input` (default): on the applied torque, τ̄ = τ + Δτ + w,
  /// the log carries the commanded τ (paper §VI, "added on the input signals");
  /// the motion then responds to w, so a log's accelerations correlate with
  /// the noise.  `measurement`: the plant gets τ + Δτ and the log carries
  /// τ + w, eq. (27)'s Y = Φθ + V with V independent of the motion.
  enum class NoiseSite { input, measurement } torque_noise_site = NoiseSite::input;
};

/// What the log carries besides t, q, τ, faults.
struct LogSpec {
  bool velocities = false;     ///< dq1..n: true joint velocity at each sample
  bool accelerations = false;  ///< ddq1..n: true joint acceleration over each sample
  /// A real controller's stamps (libfranka): each written t_k is moved by a
  /// uniform ±stamp_jitter (s, < h/2; the sample itself stays at k·h), and
  /// each sample after the first is left out with drop_probability (lost
  /// packets: gaps of 2h and more).  Seeded by the scenario seed.
  double stamp_jitter = 0.0;
  double drop_probability = 0.0;
};

/// A whole closed-loop run.
struct Scenario {
  std::string source;  ///< file loaded from
  std::string name;
  RobotDescription robot;
  double duration = 10.0;  ///< s
  int substeps = 4;        ///< RK4 sub-steps per control period
  std::uint64_t seed = 1;
  PlantSpec plant;
  TrajectorySpec trajectory;
  ControllerSpec controller;
  SensorSpec sensors;
  LogSpec log;
  std::vector<FaultSpec> faults;
};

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
  /// The most RK4 sub-steps a period took: the scenario's `substeps`, or
  /// more where the plant's Coulomb friction is stiff (docs/simulator.md).
  int max_substeps = 0;
};

/// The samples a run's log keeps and their stamps, as a real controller
/// records them (LogSpec: each sample after the first is lost with
/// drop_probability, each kept stamp after the first moved by a uniform
/// ±stamp_jitter), drawn from `seed`: every sample at k·h without either.
/// The one draw of `simulate`'s CSV (simulation_table) and of tune's runs.
struct LoggedSamples {
  std::vector<long> rows;      ///< kept sample indices, increasing, rows[0] = 0
  std::vector<double> stamps;  ///< their written times (s)
};
LoggedSamples logged_samples(const SimulationResult& result, const LogSpec& spec,
                             std::uint64_t seed);

}  // namespace hosmo
