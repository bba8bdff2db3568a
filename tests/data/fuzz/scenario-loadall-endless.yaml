# Hold-out motion of the UR22],
      [-0.203, 0.075, 0.051],
      [-0.033, -0.122, -0.061],
      [0.081, -0.063, 0.090],
      [0.062, -0.105, 0.036]]
controller:
  kp: [900, 900, 900, 225, 225, 225]
  kd: [60, 60, 60, 15, 15, 15]
sensors:
  torque_noise_variance: 0.01  # (0.1 N·m)², on the measured joint torque
  torque_noise_site: measurement
