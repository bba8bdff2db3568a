# A second, unseen UR5e motion of the same physical robot (validation).
format: hosmo-scenario/1
name: ur5e_heldout
robot: ../robots/ur5e.yaml
duration: 10
seed: 4
substeps: 4
plant:                        # one "physical UR5e" for every UR5e scenario
  relative_std: 0.02          # every base parameter off its nominal value by 2 % (1σ)
  seed: 41
  coulomb: [1.5, 1.5, 1.0, 0.4, 0.4, 0.3]   # N·m
trajectory:
  kind: fourier
  base_frequency: 0.1
  q0: [0.2, -1.4, 1.2, -1.6, -1.4, 0.3]
  a: [[0.228, 0.112, -0.074, -0.052, 0.034],
      [0.094, 0.034, -0.026, 0.011, 0.009],
      [0.041, -0.085, -0.012, -0.013, 0.022],
      [0.297, 0.135, 0.009, -0.008, -0.028],
      [-0.278, -0.142, -0.007, -0.027, -0.014],
      [0.274, 0.009, 0.014, -0.046, -0.067]]
  b: [[-0.087, -0.091, 0.002, 0.062, 0.017],
      [-0.127, 0.079, 0.040, 0.023, 0.033],
      [0.131, 0.072, -0.024, 0.060, 0.046],
      [-0.203, 0.076, 0.043, -0.006, 0.004],
      [-0.006, 0.127, 0.000, 0.050, -0.018],
      [0.268, 0.140, -0.009, 0.012, 0.059]]
controller:
  kp: [900, 900, 900, 225, 225, 225]
  kd: [60, 60, 60, 15, 15, 15]
sensors:
  torque_noise_variance: 0.01  # (0.1 N·m)², on the measured joint torque
  torque_noise_site: measurement
