# Franka Emika Panda (7 joints) from Franka's published modified DH table
# (Craig): a, d, alpha below, the flange d = 0.107 m, an upright base with
# gravity along -z.  Joint angles are libfranka's q: the zero of every
# joint is the DH zero, no offsets or sign changes.  Nominal links: the
# identified masses, centres of mass and inertias (about the centre of mass,
# in the link frame) published by Gaz et al., "Dynamic Identification of the
# Franka Emika Panda Robot With Retrieval of Feasible Parameters Using
# Penalty-Based Optimization", IEEE RA-L 4(4), 2019.  The same numbers as a
# URDF: urdf/franka_panda.urdf (franka_panda_urdf.yaml); a test checks both
# give the same model.
name: Franka Emika Panda (modified DH)
format: hosmo-robot/1
joints: 7
sample_time: 0.001                     # libfranka's 1 kHz control loop
torque_limits: [87, 87, 87, 87, 12, 12, 12]     # N·m (Franka's published joint torque limits)
velocity_limits: [2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61]   # rad/s
position_limits:                       # rad
  min: [-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973]
  max: [2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973]
kinematics:
  dh: modified
  gravity: [0, 0, -9.81]
  table:                               # a (m), d (m), alpha (rad) per joint; theta offsets 0
    - {a: 0, d: 0.333, alpha: 0}
    - {a: 0, d: 0, alpha: -1.5707963267948966}
    - {a: 0, d: 0.316, alpha: 1.5707963267948966}
    - {a: 0.0825, d: 0, alpha: 1.5707963267948966}
    - {a: -0.0825, d: 0.384, alpha: -1.5707963267948966}
    - {a: 0, d: 0, alpha: 1.5707963267948966}
    - {a: 0.088, d: 0, alpha: 1.5707963267948966}
  flange: {xyz: [0, 0, 0.107]}
links:                                 # mass (kg), com (m), inertia about the com (kg·m²): [xx, xy, xz, yy, yz, zz]
  - {mass: 4.970684, com: [0.003875, 0.002081, -0.175], inertia: [0.70337, -0.000139, 0.006772, 0.70661, 0.019169, 0.009117]}
  - {mass: 0.646926, com: [-0.003141, -0.02872, 0.003495], inertia: [0.007962, -0.003925, 0.010254, 0.02811, 0.000704, 0.025995]}
  - {mass: 3.228604, com: [0.027518, 0.039252, -0.066502], inertia: [0.037242, -0.004761, -0.011396, 0.036155, -0.012805, 0.01083]}
  - {mass: 3.587895, com: [-0.05317, 0.104419, 0.027454], inertia: [0.025853, 0.007796, -0.001332, 0.019552, 0.008641, 0.028323]}
  - {mass: 1.225946, com: [-0.011953, 0.041065, -0.038437], inertia: [0.035549, -0.002117, -0.004037, 0.029474, 0.000229, 0.008627]}
  - {mass: 1.666555, com: [0.060149, -0.014117, -0.010517], inertia: [0.001964, 0.000109, -0.001158, 0.004354, 0.000341, 0.005433]}
  - {mass: 0.735522, com: [0.010517, -0.004252, 0.061597], inertia: [0.012516, -0.000428, -0.001196, 0.010027, -0.000741, 0.004815]}
sensors:
  torque: measured                     # tau_J: sampled link-side torques, not held commands
  velocity: measured                   # dq: used instead of differentiating q
  stamps: jittered                     # host stamps around the 1 kHz grid, lost packets allowed
nominal_relative_variance: 0.1        # Var of each nominal standard parameter: 0.1 · value²
viscous: [0, 0, 0, 0, 0, 0, 0]         # N·m·s/rad: unknown beforehand, identified
# Logs in libfranka's layout: t (s), q1..q7 = RobotState::q (rad),
# dq1..dq7 = RobotState::dq (rad/s), tau1..tau7 = RobotState::tau_J, the
# measured link-side torques (N·m).  These are the default column names.
