# Tuning set of a Universal Robots UR5e (docs/tuning.md, docs/spatial.md):
# fault-injected closed-loop runs of the 6-joint arm around the identified
# model, sampled at the robot file's 500 Hz.
#  - plant: θ ~ N(θ̂, Cov θ̂) from the model (base parameters), one draw per
#    seed;
#  - five fault shapes on every joint, magnitudes a fraction of each joint's
#    torque limit {150 ×3, 28 ×3} N·m: 5 % for joints 1-3 (7.5 N·m) and 10 %
#    for the wrist (2.8 N·m), signs alternating from run to run;
#  - fault-free runs per seed for the threshold calibration, on a motion of
#    their own;
#  - a hold-out group: other seeds, other onsets, another motion.
format: hosmo-tuning/1
name: ur5e_default
covariance_scale: 1.0
fault_duration: 1.5
faults:
  - {kind: abrupt, magnitude: [0.05, 0.05, 0.05, 0.10, 0.10, 0.10]}
  - {kind: ramp, magnitude: [0.05, 0.05, 0.05, 0.10, 0.10, 0.10], ramp_time: 0.3}
  - {kind: sinusoidal, magnitude: [0.05, 0.05, 0.05, 0.10, 0.10, 0.10], frequency: 2.0}
  - {kind: intermittent, magnitude: [0.05, 0.05, 0.05, 0.10, 0.10, 0.10], period: 0.5, duty: 0.5}
  - {kind: loss_of_effectiveness, magnitude: 0.3}
sets:
  tuning:
    scenario: ../scenarios/ur5e_tune_base.yaml
    calibration_scenario: ../scenarios/ur5e_tune_calibration.yaml
    seeds: [1, 2, 3]
    onsets: [2.0, 2.3, 2.6, 2.9]
    fault_free: 2
  holdout:
    scenario: ../scenarios/ur5e_tune_holdout.yaml
    seeds: [101, 102]
    onsets: [2.15, 2.45, 2.75, 3.1]
    fault_free: 2
objective:
  penalty: 1000        # ms-equivalent per false alarm, missed or non-isolated event
  nrmse_weight: 1.0    # ms of delay worth 1 % of NRMSE
  tail_fraction: 0.2
  tail_weight: 0.5
  clearance: 0.8
bounds:
  threshold_margin: [1.1, 3.0]
  p: [0.0, 0.1]
  a: [0.0, 0.19]
  debounce: [1, 5]     # 500 Hz: an abrupt fault on its own joint within 20 ms
  gain_scale: [0.1, 10]
