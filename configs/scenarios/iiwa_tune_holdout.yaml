# Hold-out motion of the iiwa tuning set.
format: hosmo-scenario/1
name: iiwa_tune_holdout
robot: ../robots/kuka_iiwa14.yaml
duration: 5.5
substeps: 4
trajectory:
  kind: fourier
  base_frequency: 0.15
  q0: [0.3, 0.45, 0.3, -1.15, 0.3, 0.75, 0.3]
  a: [[0.154, 0.124, -0.077],
      [-0.191, 0.060, -0.054],
      [-0.060, 0.188, 0.168],
      [0.115, -0.013, -0.031],
      [0.399, -0.199, -0.067],
      [0.411, 0.221, -0.064],
      [0.125, 0.113, 0.081]]
  b: [[0.362, -0.111, 0.041],
      [0.097, 0.052, 0.041],
      [-0.396, 0.009, 0.157],
      [0.217, -0.099, 0.042],
      [-0.226, 0.024, -0.051],
      [0.412, -0.224, -0.140],
      [0.373, 0.136, -0.059]]
controller:
  kp: [3600, 3600, 3600, 3600, 14400, 14400, 14400]
  kd: [120, 120, 120, 120, 240, 240, 240]   # stiffer than the excitation's, so that faults keep to KUKA's speeds (docs/spatial.md §9)
sensors:
  torque_noise_variance: 0.04  # (0.2 N·m)², on the measured joint torque
  torque_noise_site: measurement
