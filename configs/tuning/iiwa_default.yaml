# Tuning set of a KUKA LBR iiwa 14 (docs/tuning.md, docs/spatial.md §9):
# fault-injected closed-loop runs of the 7-joint arm around the identified
# model, at the robot file's 1 kHz.
#  - plant: θ ~ N(θ̂, Cov θ̂) from the model (base parameters), one draw per
#    seed;
#  - five fault shapes on every joint, magnitudes a fraction of each joint's
#    torque limit {320, 320, 176, 176, 110, 40, 40} N·m: 3 % for joint 1
#    (9.6 N·m), 5 % for joints 2-4 (16, 8.8, 8.8 N·m), 2 % for joint 5
#    (2.2 N·m) and 2.5 % for joints 6 and 7 (1 N·m), signs alternating from
#    run to run. Larger faults on joints 1 and 5 drive the arm past KUKA's
#    joint speeds, where a real iiwa stops (docs/spatial.md §9; `tune` warns
#    about such runs);
#  - fault-free runs per seed for the threshold calibration, on a motion of
#    their own;
#  - a hold-out group: other seeds, other onsets, another motion.
format: hosmo-tuning/1
name: iiwa_default
covariance_scale: 1.0
fault_duration: 1.5
faults:
  - {kind: abrupt, magnitude: [0.03, 0.05, 0.05, 0.05, 0.02, 0.025, 0.025]}
  - {kind: ramp, magnitude: [0.03, 0.05, 0.05, 0.05, 0.02, 0.025, 0.025], ramp_time: 0.3}
  - {kind: sinusoidal, magnitude: [0.03, 0.05, 0.05, 0.05, 0.02, 0.025, 0.025], frequency: 2.0}
  - {kind: intermittent, magnitude: [0.03, 0.05, 0.05, 0.05, 0.02, 0.025, 0.025], period: 0.5, duty: 0.5}
  - {kind: loss_of_effectiveness, magnitude: 0.3}
sets:
  tuning:
    scenario: ../scenarios/iiwa_tune_base.yaml
    calibration_scenario: ../scenarios/iiwa_tune_calibration.yaml
    seeds: [1, 2, 3]
    onsets: [2.0, 2.3, 2.6, 2.9]
    fault_free: 2
  holdout:
    scenario: ../scenarios/iiwa_tune_holdout.yaml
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
  threshold_margin: [1.1, 10.0]   # a 16 N·m fault moves the light arm fast: room above the cross-talk
  p: [0.0, 0.1]
  a: [0.0, 0.19]
  debounce: [1, 10]    # the 1 kHz budget: an abrupt fault on its own joint within 20 ms
  gain_scale: [0.1, 10]
