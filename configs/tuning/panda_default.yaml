# Tuning set of a Franka Panda (docs/tuning.md, docs/spatial.md): fault-
# injected closed-loop runs of the 7-joint arm around the identified model.
#  - plant: θ ~ N(θ̂, Cov θ̂) from the model (base parameters), one draw per
#    seed;
#  - five fault shapes on every joint, magnitudes a fraction of each joint's
#    torque limit {87 ×4, 12 ×3} N·m: 5 % for joints 1-4 (4.35 N·m), 10 %
#    for joints 5 and 6 (1.2 N·m) and 5 % for joint 7 (0.6 N·m), signs
#    alternating from run to run. Joint 7 carries the least inertia: at 10 %
#    and with the other joints' gains its runs spun it at up to 10 rad/s
#    against its 2.61, where a real Panda stops (docs/spatial.md; `tune`
#    warns about such runs); its gains are stiffer too (the scenarios);
#  - the runs are logged as libfranka records (the scenarios' `log`:
#    jittered stamps, 10 % of the samples lost), as the bundled Panda logs
#    are, so the thresholds are tuned on the gaps a deployment bridges;
#  - fault-free runs per seed for the threshold calibration, on a motion of
#    their own;
#  - a hold-out group: other seeds, other onsets, another motion.
format: hosmo-tuning/1
name: panda_default
covariance_scale: 1.0
fault_duration: 1.5
faults:
  - {kind: abrupt, magnitude: [0.05, 0.05, 0.05, 0.05, 0.10, 0.10, 0.05]}
  - {kind: ramp, magnitude: [0.05, 0.05, 0.05, 0.05, 0.10, 0.10, 0.05], ramp_time: 0.3}
  - {kind: sinusoidal, magnitude: [0.05, 0.05, 0.05, 0.05, 0.10, 0.10, 0.05], frequency: 2.0}
  - {kind: intermittent, magnitude: [0.05, 0.05, 0.05, 0.05, 0.10, 0.10, 0.05], period: 0.5, duty: 0.5}
  - {kind: loss_of_effectiveness, magnitude: 0.3}
sets:
  tuning:
    scenario: ../scenarios/panda_tune_base.yaml
    calibration_scenario: ../scenarios/panda_tune_calibration.yaml
    seeds: [1, 2, 3]
    onsets: [2.0, 2.3, 2.6, 2.9]
    fault_free: 2
  holdout:
    scenario: ../scenarios/panda_tune_holdout.yaml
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
  debounce: [1, 10]    # the Panda budget: an abrupt fault on its own joint within 20 ms
  gain_scale: [0.1, 10]
