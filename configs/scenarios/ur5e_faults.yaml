# A UR5e fault run (never used for tuning): three abrupt faults of 10 % of
# their joint's torque limit, on joints 2, 3 and 5.
format: hosmo-scenario/1
name: ur5e_faults
robot: ../robots/ur5e.yaml
duration: 12
seed: 5
substeps: 4
plant:                        # one "physical UR5e" for every UR5e scenario
  relative_std: 0.02          # every base parameter off its nominal value by 2 % (1σ)
  seed: 41
  coulomb: [1.5, 1.5, 1.0, 0.4, 0.4, 0.3]   # N·m
trajectory:
  kind: fourier
  base_frequency: 0.1
  q0: [-0.2, -1.7, 1.5, -1.3, -1.7, -0.2]
  a: [[-0.131, 0.011, -0.022, 0.013, 0.013],
      [-0.174, -0.097, 0.045, -0.024, -0.021],
      [0.248, -0.007, 0.056, -0.003, 0.014],
      [-0.210, 0.040, 0.074, 0.003, 0.029],
      [0.103, -0.131, 0.052, 0.014, -0.024],
      [-0.328, 0.128, -0.006, 0.038, 0.053]]
  b: [[0.107, 0.105, -0.018, 0.038, -0.006],
      [0.174, 0.076, -0.054, -0.036, -0.023],
      [0.233, -0.016, 0.021, -0.025, 0.001],
      [-0.068, -0.045, 0.017, 0.013, 0.049],
      [0.109, 0.129, 0.071, 0.074, 0.021],
      [-0.236, 0.126, 0.108, 0.071, 0.010]]
controller:
  kp: [900, 900, 900, 225, 225, 225]
  kd: [60, 60, 60, 15, 15, 15]
sensors:
  torque_noise_variance: 0.01  # (0.1 N·m)², on the measured joint torque
  torque_noise_site: measurement
faults:
  - {kind: abrupt, joint: 2, start: 2.0, end: 4.0, magnitude: -15}
  - {kind: abrupt, joint: 3, start: 5.0, end: 7.0, magnitude: 15}
  - {kind: abrupt, joint: 5, start: 8.0, end: 10.0, magnitude: -2.8}
