# Fault-free calibration motion of the UR5e tuning set.
format: hosmo-scenario/1
name: ur5e_tune_calibration
robot: ../robots/ur5e.yaml
duration: 10
substeps: 4
trajectory:
  kind: fourier
  base_frequency: 0.1
  q0: [-0.1, -1.6, 1.5, -1.6, -1.6, -0.1]
  a: [[0.061, 0.060, 0.049, 0.055],
      [0.096, 0.084, -0.063, -0.003],
      [0.222, 0.037, 0.067, -0.048],
      [-0.019, -0.076, 0.009, 0.011],
      [-0.292, -0.085, -0.044, 0.062],
      [0.186, -0.119, 0.069, -0.063]]
  b: [[0.059, -0.093, -0.083, 0.046],
      [-0.116, -0.057, 0.064, 0.037],
      [-0.105, 0.115, 0.007, 0.022],
      [-0.177, 0.132, 0.038, 0.070],
      [0.236, -0.060, -0.028, -0.050],
      [-0.248, -0.152, -0.046, 0.018]]
controller:
  kp: [900, 900, 900, 225, 225, 225]
  kd: [60, 60, 60, 15, 15, 15]
sensors:
  torque_noise_variance: 0.01  # (0.1 N·m)², on the measured joint torque
  torque_noise_site: measurement
