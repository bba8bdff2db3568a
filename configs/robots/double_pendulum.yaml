# Real two-link arm in a vertical plane (DFKI RIC Underactuated Robotics Lab,
# double_pendulum design A.0): the real-data check of identification.  Logs in
# datasets/double_pendulum/ are read through the column map below.
#
# Nominal parameters: the lab's published ones (published_model_parameters.yml)
# mapped onto this project's base parameters (docs/model.md):
# Their B: M11 = I1 + I2 + m2 l1² + 2 m2 l1 r2 c2 + gr²·Ir + Ir,
#          M12 = I2 + m2 l1 r2 c2 − gr·Ir,   M22 = I2 + gr²·Ir, which is exactly
#   gamma1 = Γ2 = I2 − gr·Ir                   (from M12)
#   gamma2 = Γ1 = I1 + I2 + m2 l1² + gr²·Ir + Ir  (M11; joint 1's armature is part of Γ1)
#   ia2 = gr²·Ir + gr·Ir                        (M22 − Γ2)
#   gamma3 = μ1 = m1 r1 + m2 l1      gamma4 = μ2 = m2 r2
#   gamma5, gamma6 = b1, b2 (viscous)
#   fc1, fc2 = cf·π/2: their cf·atan(100 q̇) ≈ (cf·π/2)·tanh(q̇/v_c) with the
#                      same slope at zero, v_c = π/200 = 0.0157 rad/s
format: hosmo-robot/1
name: double pendulum (DFKI design A.0)
joints: 2
lengths: [0.3, 0.2]
gravity: 9.81
sample_time: 0.002             # nominal; the logs are at 2.0 ms, with a few gaps of 2.4-3.6 ms
coulomb_velocity: 0.015707963267948967
torque_limits: [10, 10]
reducer_ratios: [6, 6]
parameters:
  extras: [coulomb, armature]
  names: [gamma1, gamma2, gamma3, gamma4, gamma5, gamma6, fc1, fc2, ia2]
  values: [0.02346418741072719, 0.1346196310173472, 0.3491179686183581, 0.11106480098399991,
           0.001, 0.001, 0.14608405839192537, 0.12252211349000193, 0.003216905140193297]
  # The prior of identify --prior: each published value trusted to about
  # ±20 % (1σ), Var = (0.2 · value)².
  variances: [2.20227e-05, 0.000724898, 0.00487533, 0.000493416, 4e-08, 4e-08, 0.000853622, 0.000600467, 4.13939e-07]
joint_convention:
  # Their zero: both links hanging down.  Here q = 0 is along +x, so joint 1
  # is offset by -π/2; joint 2 is relative and keeps its zero.
  offset: [-1.5707963267948966, 0.0]
  sign: [1, 1]
log_columns:
  t: time
  q: [pos_meas1, pos_meas2]
  dq: [vel_meas1, vel_meas2]
  tau: [tau_meas1, tau_meas2]
