# Hold-out run of the default tuning set: another 5.5 s motion (other
# offsets, harmonics and base frequency than tune_base.yaml), so the hold-out
# figures show whether the tuned observer generalises beyond the motion it
# was tuned on.
format: hosmo-scenario/1
name: tune_holdout
robot: ../robots/comau_smart3.yaml
duration: 5.5
plant:
  coulomb: [10.0, 3.0, 1.0]
trajectory:
  kind: fourier
  base_frequency: 0.15
  q0: [0.4, -0.7, 0.6]
  a: [[-0.20, 0.15, 0.10], [0.30, -0.15, -0.10], [-0.30, 0.30, 0.15]]
  b: [[0.10, -0.15, 0.10], [-0.20, 0.15, 0.05], [0.30, -0.20, 0.20]]
controller:
  kp: [400, 400, 400]
  kd: [40, 40, 40]
sensors:
  torque_noise_variance: 1.0
