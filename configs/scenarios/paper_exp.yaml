# The paper's experiments (§VII) in simulation: abrupt faults of -50, -20 and
# -10 N·m (about 20% of each actuator's limit) on joints 1, 2 and 3, one after
# the other, on the same mismatched "physical robot" as excitation.yaml
# (parameters drawn from Table II's variances with plant seed 7, unmodelled
# Coulomb friction, 2 kg payload), so a model identified from excitation.csv
# is that robot's model.
format: hosmo-scenario/1
name: paper_exp
robot: ../robots/comau_smart3.yaml
duration: 13
seed: 31
plant:
  sample_variance: true
  seed: 7
  coulomb: [12.0, 4.0, 1.0]
  payload: 2.0
trajectory:
  kind: fourier
  base_frequency: 0.1
  q0: [0.3, -0.6, 0.5]
  a: [[0.30, -0.20, 0.10], [-0.30, 0.20, 0.15], [0.40, -0.30, 0.25]]
  b: [[0.20, 0.10, -0.10], [0.20, -0.15, 0.10], [-0.30, 0.20, -0.20]]
controller:
  kp: [400, 400, 400]
  kd: [40, 40, 40]
sensors:
  torque_noise_variance: 1.0
faults:
  - {joint: 1, kind: abrupt, start: 3.0, end: 5.0, magnitude: -50.0}
  - {joint: 2, kind: abrupt, start: 6.0, end: 8.0, magnitude: -20.0}
  - {joint: 3, kind: abrupt, start: 9.0, end: 11.0, magnitude: -10.0}
