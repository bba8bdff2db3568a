# Slow faults on the paper's §VII motion and plant (issue 13): a ramp on
# joint 1, a sinusoid starting at zero on joint 2, a ramp on joint 3, with
# the §VII magnitudes. Never used for identification or tuning: the main job
# observes it with every decision kind (docs/tuning.md, "Decision kinds").
format: hosmo-scenario/1
name: slow_faults
robot: ../robots/comau_smart3.yaml
duration: 13
seed: 37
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
  - {joint: 1, kind: ramp, start: 3.0, end: 5.0, magnitude: -50.0, ramp_time: 1.0}
  - {joint: 2, kind: sinusoidal, start: 6.0, end: 8.0, magnitude: 20.0, frequency: 1.0}
  - {joint: 3, kind: ramp, start: 9.0, end: 11.0, magnitude: 10.0, ramp_time: 1.0}
