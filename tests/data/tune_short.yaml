# A 3 s run for the tuning tests (tests/test_tune.cpp).
format: hosmo-scenario/1
name: tune_short
robot: ../../configs/robots/comau_smart3.yaml
duration: 3
substeps: 2
plant:
  coulomb: [10.0, 3.0, 1.0]
trajectory:
  kind: fourier
  base_frequency: 0.2
  q0: [0.2, -0.5, 0.4]
  a: [[0.25, -0.15], [-0.25, 0.20], [0.35, -0.25]]
  b: [[0.15, 0.10], [0.20, -0.10], [-0.25, 0.20]]
controller:
  kp: [400, 400, 400]
  kd: [40, 40, 40]
sensors:
  torque_noise_variance: 1.0
