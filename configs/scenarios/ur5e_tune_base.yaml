# Base run of the UR5e tuning set (configs/tuning/ur5e_default.yaml): a
# 5 s Fourier motion that no bundled UR5e dataset uses.  The tuner puts the
# identified model in, draws the plant from its covariance and injects the
# faults; the motion, the controller and the sensors stay from here.
format: hosmo-scenario/1
name: ur5e_tune_base
robot: ../robots/ur5e.yaml
duration: 5
substeps: 4
trajectory:
  kind: fourier
  base_frequency: 0.2
  q0: [0.1, -1.5, 1.3, -1.5, -1.5, 0.1]
  a: [[-0.132, -0.099, -0.017],
      [-0.138, -0.087, -0.013],
      [0.209, 0.075, 0.044],
      [-0.167, 0.011, -0.045],
      [-0.196, -0.118, -0.057],
      [0.299, 0.115, 0.072]]
  b: [[0.150, -0.077, -0.032],
      [0.051, 0.046, 0.047],
      [0.190, -0.103, 0.018],
      [0.103, 0.002, -0.064],
      [-0.016, -0.123, 0.087],
      [0.256, 0.017, -0.047]]
controller:
  kp: [900, 900, 900, 225, 225, 225]
  kd: [60, 60, 60, 15, 15, 15]
sensors:
  torque_noise_variance: 0.01  # (0.1 N·m)², on the measured joint torque
  torque_noise_site: measurement
