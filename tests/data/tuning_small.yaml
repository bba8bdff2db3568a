# A small tuning set for the tests: two fault shapes on every joint, one
# plant seed, one fault-free run; the hold-out has another seed and onsets.
format: hosmo-tuning/1
name: small
fault_duration: 1.0
faults:
  - {kind: abrupt, magnitude: [0.02, 0.03, 0.10]}
  - {kind: ramp, magnitude: [0.02, 0.03, 0.10], ramp_time: 0.2}
sets:
  tuning: {scenario: tune_short.yaml, seeds: [1], onsets: [1.3, 1.6], fault_free: 1}
  holdout: {scenario: tune_short.yaml, seeds: [9], onsets: [1.45], fault_free: 1}
