# A Universal Robots UR5e excitation at 500 Hz (configs/robots/ur5e.yaml),
# for identification: the optimal Fourier motion (period 10 s, cond(Φ) 41.7
# on the base parameters with Coulomb friction) that this command designs:
#   hosmo excite --robot configs/robots/ur5e.yaml --out traj.yaml \
#     --q0 0 -1.57 1.4 -1.4 -1.57 0 --range 1 0.6 0.8 1 1 1.2 \
#     --velocity-limit 1.5 1.5 1.5 2 2 2 --acceleration-limit 5 5 5 8 8 8 \
#     --extras coulomb --max-evals 1500 --seed 1
format: hosmo-scenario/1
name: ur5e_excitation
robot: ../robots/ur5e.yaml
duration: 20
seed: 3
substeps: 4
plant:                        # one "physical UR5e" for every UR5e scenario
  relative_std: 0.02          # every base parameter off its nominal value by 2 % (1σ)
  seed: 41
  coulomb: [1.5, 1.5, 1.0, 0.4, 0.4, 0.3]   # N·m
trajectory:
  kind: fourier
  base_frequency: 0.1
  q0: [0, -1.57, 1.4, -1.4, -1.57, 0]
  a:
    - [-0.2675, 0.07500000000000001, 0.19999999999999998, -0.037500000000000006, 0.029999999999999995]
    - [0.1175, -0.07500000000000001, -0.05, 0.037500000000000006, -0.029999999999999995]
    - [0.09250000000000001, -0.07500000000000001, 0.05, -0.037500000000000006, -0.029999999999999995]
    - [-0.023333333333333345, 0.1, -0.06666666666666667, -0.05, 0.04000000000000001]
    - [0.15666666666666668, -0.1, -0.06666666666666667, 0.05, -0.04000000000000001]
    - [0.12333333333333335, -0.1, 0.06666666666666667, -0.05, -0.04000000000000001]
  b:
    - [-0.45, 0.3, 0.05, -0.037500000000000006, -0.029999999999999995]
    - [5.551115123125783e-17, 0.07500000000000001, -0.05, -0.037500000000000006, 0.029999999999999995]
    - [0.3, -0.07500000000000001, -0.05, 0.037500000000000006, -0.029999999999999995]
    - [0.4, -0.1, 0.06666666666666667, -0.05, -0.04000000000000001]
    - [-2.7755575615628914e-17, 0.1, -0.06666666666666667, -0.05, 0.04000000000000001]
    - [0.4, -0.1, -0.06666666666666667, 0.05, -0.04000000000000001]
controller:
  kp: [900, 900, 900, 225, 225, 225]
  kd: [60, 60, 60, 15, 15, 15]
sensors:
  torque_noise_variance: 0.01  # (0.1 N·m)², on the measured joint torque
  torque_noise_site: measurement
