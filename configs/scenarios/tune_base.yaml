# Base run of the default tuning set (configs/tuning/comau_default.yaml): a
# 5 s Fourier motion of the COMAU arm that no bundled dataset uses.  The
# tuner replaces the robot's parameters with the identified model's, draws the
# plant from its covariance, sets the seeds and injects the faults; what stays
# from here is the motion, the controller, the sensors and the unmodelled
# Coulomb friction (a rough guess of the real arm's, not its exact value).
format: hosmo-scenario/1
name: tune_base
robot: ../robots/comau_smart3.yaml
duration: 5
plant:
  coulomb: [10.0, 3.0, 1.0]
trajectory:
  kind: fourier
  base_frequency: 0.2
  q0: [0.2, -0.5, 0.4]
  a: [[0.25, -0.15, 0.10], [-0.25, 0.20, 0.10], [0.35, -0.25, 0.20]]
  b: [[0.15, 0.10, -0.10], [0.20, -0.10, 0.10], [-0.25, 0.20, -0.15]]
controller:
  kp: [400, 400, 400]
  kd: [40, 40, 40]
sensors:
  torque_noise_variance: 1.0
