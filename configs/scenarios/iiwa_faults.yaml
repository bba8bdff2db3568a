# A KUKA iiwa 14 fault run (never used for tuning), of the same physical
# robot as iiwa_excitation: three abrupt faults, on joints 2 and 4 of 10 %
# of their torque limit (320/320/176/176/110/40/40 N·m), on the wrist's
# joint 6 of 2.5 % (1 N·m: its link has 0.0047 kg·m² about its axis, and
# there is no rotor inertia on the link side of the torque sensor).
# The wrist gains are stiffer than the excitation's so that no fault of the
# tuning set throws the wrist far off its motion (docs/spatial.md §9).
format: hosmo-scenario/1
name: iiwa_faults
robot: ../robots/kuka_iiwa14.yaml
duration: 12
seed: 5
substeps: 4
plant:                        # one "physical iiwa" for every iiwa scenario
  relative_std: 0.05          # every base parameter off its nominal value by 5 % (1σ)
  seed: 51
  coulomb: [1.0, 1.0, 0.8, 0.8, 0.5, 0.3, 0.3]   # N·m
trajectory:
  kind: fourier
  base_frequency: 0.1
  q0: [0.2, 0.6, -0.2, -1.1, 0.2, 0.9, -0.2]
  a: [[-0.195, 0.055, 0.026, -0.003, -0.033],
      [-0.132, -0.017, 0.008, -0.029, 0.016],
      [0.228, 0.035, -0.094, -0.026, 0.000],
      [-0.191, 0.109, -0.008, 0.007, -0.016],
      [0.192, -0.100, 0.107, 0.067, 0.035],
      [0.297, -0.136, 0.128, 0.088, -0.016],
      [-0.391, -0.168, 0.060, 0.102, -0.001]]
  b: [[0.171, 0.090, 0.002, 0.001, -0.031],
      [-0.071, -0.036, -0.041, 0.033, 0.013],
      [-0.233, 0.137, -0.027, -0.052, 0.039],
      [-0.008, -0.080, -0.079, 0.047, -0.027],
      [0.180, 0.028, 0.052, -0.065, -0.003],
      [-0.122, -0.022, -0.035, 0.112, -0.021],
      [-0.007, 0.021, 0.068, -0.057, 0.018]]
controller:
  kp: [3600, 3600, 3600, 3600, 14400, 14400, 14400]
  kd: [120, 120, 120, 120, 240, 240, 240]   # stiffer than the excitation's, so that faults keep to KUKA's speeds (docs/spatial.md §9)
sensors:
  torque_noise_variance: 0.04  # (0.2 N·m)², on the measured joint torque
  torque_noise_site: measurement
faults:
  - {kind: abrupt, joint: 2, start: 2.0, end: 4.0, magnitude: -32}
  - {kind: abrupt, joint: 4, start: 5.0, end: 7.0, magnitude: 17.6}
  - {kind: abrupt, joint: 6, start: 8.0, end: 10.0, magnitude: -1}
