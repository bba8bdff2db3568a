# Fault-free calibration runs of the default tuning set: a 10 s motion of its
# own, so the thresholds (calibrated on these runs) meet another motion in the
# fault runs (tune_base.yaml), as a deployed config meets motions it was not
# calibrated on.
format: hosmo-scenario/1
name: tune_calibration
robot: ../robots/comau_smart3.yaml
duration: 10
plant:
  coulomb: [10.0, 3.0, 1.0]
trajectory:
  kind: fourier
  base_frequency: 0.1
  q0: [0.1, -0.4, 0.3]
  a: [[0.25, -0.20, 0.15, 0.10], [-0.30, 0.25, 0.15, -0.10], [0.40, -0.30, 0.30, 0.20]]
  b: [[0.20, 0.10, -0.10, 0.05], [0.20, -0.20, 0.10, 0.10], [-0.35, 0.25, -0.20, 0.15]]
controller:
  kp: [400, 400, 400]
  kd: [40, 40, 40]
sensors:
  torque_noise_variance: 1.0
