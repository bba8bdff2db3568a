# Hold-out runs of the Panda tuning set: another 5.5 s motion.
format: hosmo-scenario/1
name: panda_tune_holdout
robot: ../robots/franka_panda.yaml
duration: 5.5
substeps: 4
trajectory:
  kind: fourier
  base_frequency: 0.15
  q0: [0.3, -0.4, 0.1, -2.0, 0.2, 1.6, 0.4]
  a: [[-0.082, 0.063, 0.063],
      [0.119, -0.107, -0.092],
      [-0.12, -0.093, 0.08],
      [-0.126, 0.011, -0.097],
      [-0.07, -0.023, 0.115],
      [0.037, -0.165, -0.076],
      [-0.12, 0.126, 0.105]]
  b: [[0.104, 0.111, 0.083],
      [0.153, 0.1, -0.083],
      [0.119, -0.004, 0.087],
      [0.022, -0.024, -0.046],
      [-0.024, -0.063, -0.13],
      [0.109, 0.101, 0.165],
      [0.065, 0.018, 0.084]]
controller:
  kp: [400, 400, 400, 400, 400, 400, 3600]
  kd: [40, 40, 40, 40, 40, 40, 120]    # joint 7 stiffer: its faults keep to its speed (panda_default.yaml)
sensors:
  torque_noise_variance: 0.01  # (0.1 N·m)², on the measured torque as libfranka's tau_J
  torque_noise_site: measurement
log:                           # as libfranka records, like the bundled Panda logs
  stamp_jitter: 0.0003         # s: steps of 0.7 to 1.3 ms
  drop_probability: 0.1        # lost packets: gaps of 2 ms and more
