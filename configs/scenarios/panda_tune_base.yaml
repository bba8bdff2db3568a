# Base run of the Panda tuning set (configs/tuning/panda_default.yaml): a
# 5 s Fourier motion that no bundled Panda dataset uses.  The tuner puts the
# identified model in, draws the plant from its covariance and injects the
# faults; the motion, the controller and the sensors stay from here.
format: hosmo-scenario/1
name: panda_tune_base
robot: ../robots/franka_panda.yaml
duration: 5
substeps: 4
trajectory:
  kind: fourier
  base_frequency: 0.2
  q0: [0.1, -0.3, 0.2, -1.9, 0.1, 1.7, 0.2]
  a: [[-0.019, 0.024, 0.17],
      [-0.014, 0.003, 0.035],
      [-0.126, 0.005, 0.052],
      [0.117, -0.162, -0.079],
      [-0.164, 0.124, 0.077],
      [-0.183, 0.193, 0.186],
      [0.062, 0.046, -0.137]]
  b: [[-0.194, 0.011, -0.176],
      [-0.124, -0.103, -0.188],
      [-0.014, -0.024, 0.137],
      [0.008, 0.056, -0.0],
      [0.065, -0.017, -0.089],
      [0.199, 0.198, 0.136],
      [0.083, -0.074, -0.108]]
controller:
  kp: [400, 400, 400, 400, 400, 400, 3600]
  kd: [40, 40, 40, 40, 40, 40, 120]    # joint 7 stiffer: its faults keep to its speed (panda_default.yaml)
sensors:
  torque_noise_variance: 0.01  # (0.1 N·m)², on the measured torque as libfranka's tau_J
  torque_noise_site: measurement
log:                           # as libfranka records, like the bundled Panda logs
  stamp_jitter: 0.0003         # s: steps of 0.7 to 1.3 ms
  drop_probability: 0.1        # lost packets: gaps of 2 ms and more
