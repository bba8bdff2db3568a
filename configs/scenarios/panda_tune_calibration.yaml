# Fault-free runs of the Panda tuning set: a 10 s motion of their own, so the
# thresholds are calibrated on motions the fault runs do not share.
format: hosmo-scenario/1
name: panda_tune_calibration
robot: ../robots/franka_panda.yaml
duration: 10
substeps: 4
trajectory:
  kind: fourier
  base_frequency: 0.1
  q0: [-0.1, -0.2, -0.1, -1.7, -0.1, 1.9, -0.1]
  a: [[-0.006, 0.038, 0.04, -0.086],
      [-0.117, -0.03, -0.054, 0.074],
      [0.046, 0.024, 0.014, 0.039],
      [-0.085, -0.014, -0.081, 0.097],
      [-0.106, 0.077, -0.102, 0.045],
      [-0.039, -0.023, 0.082, -0.116],
      [-0.105, 0.1, 0.002, -0.098]]
  b: [[0.117, 0.107, -0.093, -0.018],
      [-0.088, -0.045, 0.029, -0.081],
      [0.047, -0.108, -0.079, 0.076],
      [-0.024, -0.019, 0.023, -0.006],
      [-0.028, -0.113, 0.054, 0.112],
      [0.114, 0.039, -0.034, -0.033],
      [0.046, 0.042, -0.093, -0.064]]
controller:
  kp: [400, 400, 400, 400, 400, 400, 3600]
  kd: [40, 40, 40, 40, 40, 40, 120]    # joint 7 stiffer: its faults keep to its speed (panda_default.yaml)
sensors:
  torque_noise_variance: 0.01  # (0.1 N·m)², on the measured torque as libfranka's tau_J
  torque_noise_site: measurement
log:                           # as libfranka records, like the bundled Panda logs
  stamp_jitter: 0.0003         # s: steps of 0.7 to 1.3 ms
  drop_probability: 0.1        # lost packets: gaps of 2 ms and more
