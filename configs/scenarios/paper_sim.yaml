# The paper's simulation (§VI): the identified COMAU model as the plant, input
# noise of variance 1 N²m², and three simultaneous actuator faults: a
# sinusoidal fault on joint 1 and abrupt faults on joints 2 and 3.
format: hosmo-scenario/1
name: paper_sim
robot: ../robots/comau_smart3.yaml
duration: 12
seed: 21
trajectory:
  kind: fourier
  base_frequency: 0.1
  q0: [0.3, -0.6, 0.5]
  a: [[0.30, -0.20, 0.10], [-0.30, 0.20, 0.15], [0.40, -0.30, 0.25]]
  b: [[0.20, 0.10, -0.10], [0.20, -0.15, 0.10], [-0.30, 0.20, -0.20]]
controller:
  kp: [400, 400, 400]
  kd: [40, 40, 40]
sensors:
  torque_noise_variance: 1.0
faults:
  - {joint: 1, kind: sinusoidal, start: 3.0, end: 9.0, magnitude: 50.0, frequency: 0.5}
  - {joint: 2, kind: abrupt, start: 4.0, end: 8.0, magnitude: -20.0}
  - {joint: 3, kind: abrupt, start: 5.0, end: 10.0, magnitude: -10.0}
