# Base run of the iiwa tuning set (configs/tuning/iiwa_default.yaml): a
# 5 s Fourier motion that no other iiwa scenario uses.  The tuner puts the
# identified model in, draws the plant from its covariance and injects the
# faults; the motion, the controller and the sensors stay from here.
format: hosmo-scenario/1
name: iiwa_tune_base
robot: ../robots/kuka_iiwa14.yaml
duration: 5
substeps: 4
trajectory:
  kind: fourier
  base_frequency: 0.2
  q0: [0.1, 0.4, 0.2, -1.3, 0.1, 0.7, 0.2]
  a: [[0.385, -0.151, -0.134],
      [0.119, -0.061, 0.102],
      [0.110, 0.234, 0.067],
      [0.354, 0.042, -0.059],
      [0.656, 0.205, 0.230],
      [-0.268, 0.253, -0.069],
      [-0.351, 0.160, 0.055]]
  b: [[0.419, -0.133, -0.106],
      [-0.211, 0.181, -0.047],
      [0.460, 0.113, -0.163],
      [-0.287, 0.162, 0.026],
      [0.099, 0.149, 0.056],
      [0.312, 0.252, 0.056],
      [-0.309, -0.221, 0.010]]
controller:
  kp: [3600, 3600, 3600, 3600, 14400, 14400, 14400]
  kd: [120, 120, 120, 120, 240, 240, 240]   # stiffer than the excitation's, so that faults keep to KUKA's speeds (docs/spatial.md §9)
sensors:
  torque_noise_variance: 0.04  # (0.2 N·m)², on the measured joint torque
  torque_noise_site: measurement
