# Default tuning set of `hosmo tune` (docs/tuning.md): fault-injected
# closed-loop runs of the COMAU arm around the identified model.
#  - plant: θ ~ N(θ̂, Cov θ̂) from the model, one draw per seed, plus the base
#    scenario's unmodelled Coulomb friction when the model has no Coulomb
#    columns (a model with them carries its own friction in θ̂);
#  - five fault shapes on every joint, magnitudes a fraction of each joint's
#    torque limit {1825, 528, 71} N·m (36, 16 and 7 N·m: the paper's §VII
#    faults are 50, 20 and 10 N·m), signs alternating from run to run;
#  - fault-free runs per seed for the threshold calibration, on a motion of
#    their own (thresholds must hold on motions they were not calibrated on);
#  - a hold-out group: other seeds, other onsets, another motion, and plants
#    that differ from the tuning model by a friction change it does not have
#    (+[0.3, 0.1, 0.02] N·m Coulomb, about 2.5 % of the identified friction).
#    A payload change is not tolerable mismatch for this method: 0.1 kg at
#    the tip (1.5 N·m on joint 2, whose threshold is 0.9 N·m) alarms as a
#    fault would (docs/tuning.md).
format: hosmo-tuning/1
name: comau_default
covariance_scale: 1.0
fault_duration: 1.5
faults:
  - {kind: abrupt, magnitude: [0.02, 0.03, 0.10]}
  - {kind: ramp, magnitude: [0.02, 0.03, 0.10], ramp_time: 0.3}
  - {kind: sinusoidal, magnitude: [0.02, 0.03, 0.10], frequency: 2.0}
  - {kind: intermittent, magnitude: [0.02, 0.03, 0.10], period: 0.5, duty: 0.5}
  - {kind: loss_of_effectiveness, magnitude: 0.3}
sets:
  tuning:
    scenario: ../scenarios/tune_base.yaml              # the fault runs' motion
    calibration_scenario: ../scenarios/tune_calibration.yaml  # the fault-free runs'
    seeds: [1, 2, 3, 4]
    onsets: [2.0, 2.3, 2.6, 2.9]
    fault_free: 2
  holdout:
    scenario: ../scenarios/tune_holdout.yaml           # another motion, fault-free runs too
    seeds: [101, 102]
    onsets: [2.15, 2.45, 2.75, 3.1]
    fault_free: 2
    mismatch: {coulomb: [0.3, 0.1, 0.02]}
objective:
  penalty: 1000        # ms-equivalent per false alarm, missed or non-isolated event
  nrmse_weight: 1.0    # ms of delay worth 1 % of NRMSE
  tail_fraction: 0.2   # robustness: mean of the worst 20 % of event scores...
  tail_weight: 0.5     # ...weighted half against the mean
  clearance: 0.8       # |estimate| / T outside fault windows stays below 0.8 on every run
bounds:
  threshold_margin: [1.1, 3.0]
  p: [0.0, 0.1]
  a: [0.0, 0.19]
  debounce: [1, 20]
  gain_scale: [0.1, 10]
