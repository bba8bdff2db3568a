# Fault-free Fourier excitation of the COMAU arm with a realistic mismatch:
# plant parameters drawn from Table II's variances, unmodelled Coulomb friction
# and a 2 kg payload; the paper's input noise.  Positions only in the log.
format: hosmo-scenario/1
name: excitation
robot: ../robots/comau_smart3.yaml
duration: 40
seed: 12
substeps: 4
plant:                        # the "physical robot" shared with paper_exp.yaml
  sample_variance: true
  seed: 7                     # same parameter draw in every scenario of this robot
  coulomb: [12.0, 4.0, 1.0]   # N·m, not in the paper's model
  payload: 2.0                # kg at the tip of link 3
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
log:
  velocities: false
  accelerations: false
