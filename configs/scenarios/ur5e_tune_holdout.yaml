# Hold-out motion of the UR5e tuning set.
format: hosmo-scenario/1
name: ur5e_tune_holdout
robot: ../robots/ur5e.yaml
duration: 5.5
substeps: 4
trajectory:
  kind: fourier
  base_frequency: 0.15
  q0: [0.3, -1.45, 1.25, -1.45, -1.45, 0.3]
  a: [[0.147, 0.080, -0.002],
      [-0.095, -0.100, 0.022],
      [-0.015, 0.065, -0.021],
      [0.162, -0.068, 0.060],
      [0.138, -0.026, 0.008],
      [0.127, -0.107, 0.013]]
  b: [[0.153, -0.059, 0.051],
      [0.074, 0.069, -0.022],
      [-0.203, 0.075, 0.051],
      [-0.033, -0.122, -0.061],
      [0.081, -0.063, 0.090],
      [0.062, -0.105, 0.036]]
controller:
  kp: [900, 900, 900, 225, 225, 225]
  kd: [60, 60, 60, 15, 15, 15]
sensors:
  torque_noise_variance: 0.01  # (0.1 N·m)², on the measured joint torque
  torque_noise_site: measurement
