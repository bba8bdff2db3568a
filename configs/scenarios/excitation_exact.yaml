# Fault-free Fourier excitation of the COMAU arm, exact-model plant with the
# Table II parameters and torque noise of variance 1 N²m² (§VI) entering as
# eq. (27)'s V: Y = Φθ + V with V independent of the motion (noise site
# 'measurement'; see docs/simulator.md for why the site matters to a fit).
# Used to check the simulator against the paper's model and to identify it.
format: hosmo-scenario/1
name: excitation_exact
robot: ../robots/comau_smart3.yaml
duration: 40
seed: 11
substeps: 4
trajectory:
  kind: fourier
  base_frequency: 0.1          # period 10 s; 5 harmonics up to 0.5 Hz
  q0: [0.3, -0.6, 0.5]
  a: [[0.30, -0.20, 0.15, 0.10, -0.08],
      [-0.35, 0.25, 0.20, -0.15, 0.12],
      [0.50, -0.40, 0.35, 0.30, -0.25]]
  b: [[0.20, 0.15, -0.10, 0.08, 0.06],
      [0.25, -0.20, 0.15, 0.10, -0.10],
      [-0.45, 0.30, -0.30, 0.25, 0.20]]
controller:
  kp: [400, 400, 400]
  kd: [40, 40, 40]
sensors:
  torque_noise_variance: 1.0
  torque_noise_site: measurement
log:
  velocities: true
  accelerations: true
