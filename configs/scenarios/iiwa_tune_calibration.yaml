# Fault-free calibration motion of the iiwa tuning set.
format: hosmo-scenario/1
name: iiwa_tune_calibration
robot: ../robots/kuka_iiwa14.yaml
duration: 10
substeps: 4
trajectory:
  kind: fourier
  base_frequency: 0.1
  q0: [-0.1, 0.55, -0.1, -1.25, -0.1, 0.85, -0.1]
  a: [[0.425, 0.225, 0.131, -0.104],
      [-0.067, -0.006, -0.020, -0.002],
      [0.010, 0.097, -0.039, -0.092],
      [0.250, -0.036, 0.046, -0.017],
      [-0.057, 0.241, 0.067, -0.029],
      [0.148, -0.071, -0.060, -0.047],
      [-0.160, -0.061, -0.067, -0.046]]
  b: [[0.092, -0.038, 0.010, -0.093],
      [-0.104, -0.045, 0.015, -0.004],
      [0.235, 0.037, 0.044, 0.025],
      [0.038, 0.043, -0.033, -0.055],
      [0.315, -0.352, -0.237, -0.098],
      [-0.217, -0.053, 0.011, 0.038],
      [0.262, 0.023, -0.076, -0.093]]
controller:
  kp: [3600, 3600, 3600, 3600, 14400, 14400, 14400]
  kd: [120, 120, 120, 120, 240, 240, 240]   # stiffer than the excitation's, so that faults keep to KUKA's speeds (docs/spatial.md §9)
sensors:
  torque_noise_variance: 0.04  # (0.2 N·m)², on the measured joint torque
  torque_noise_site: measurement
