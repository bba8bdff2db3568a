# Franka Emika Panda (7 joints) from a URDF (urdf/franka_panda.urdf, read
# with urdfdom): the same kinematics and nominal links as franka_panda.yaml.
# Position, velocity and torque limits come from the URDF's <limit>
# elements; the inertial parameters from its <inertial> elements.
name: Franka Emika Panda (URDF)
format: hosmo-robot/1
joints: 7
sample_time: 0.001
kinematics:
  urdf: urdf/franka_panda.urdf         # relative to this file
  base_link: panda_link0
  tip_link: panda_link8                # the flange
  gravity: [0, 0, -9.81]
sensors:
  torque: measured                     # tau_J: sampled link-side torques, not held commands
  velocity: measured                   # dq: used instead of differentiating q
  stamps: jittered                     # host stamps around the 1 kHz grid, lost packets allowed
nominal_relative_variance: 0.1        # Var of each nominal standard parameter: 0.1 · value²
viscous: [0, 0, 0, 0, 0, 0, 0]         # N·m·s/rad: unknown beforehand, identified
# Logs in libfranka's layout: t (s), q1..q7 = RobotState::q (rad),
# dq1..dq7 = RobotState::dq (rad/s), tau1..tau7 = RobotState::tau_J, the
# measured link-side torques (N·m).  These are the default column names.
