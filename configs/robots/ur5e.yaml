# Universal Robots UR5e (6 joints) from UR's published classic DH table and
# link masses and centres of mass ("DH Parameters for calculations of
# kinematics and dynamics", Universal Robots).  The centres of mass are in
# the classic DH link frames, as UR gives them.  UR publishes no inertia
# tensors for the UR5e (it calls them negligible); the nominal inertia of
# each link here is hosmo's assumption, a solid sphere of radius 5 cm about
# the centre of mass (0.4 m r²), with a large relative variance.  Joint
# angles are UR's: the DH zero.
format: hosmo-robot/1
name: Universal Robots UR5e (classic DH)
joints: 6
sample_time: 0.002                     # UR's 500 Hz real-time interface
torque_limits: [150, 150, 150, 28, 28, 28]            # N·m (joint sizes 3, 3, 3, 1, 1, 1)
velocity_limits: [3.1416, 3.1416, 3.1416, 3.1416, 3.1416, 3.1416]   # rad/s
position_limits:
  min: [-6.2832, -6.2832, -3.1416, -6.2832, -6.2832, -6.2832]
  max: [6.2832, 6.2832, 3.1416, 6.2832, 6.2832, 6.2832]
kinematics:
  dh: classic
  gravity: [0, 0, -9.81]
  table:                               # a (m), d (m), alpha (rad); theta offsets 0
    - {a: 0, d: 0.1625, alpha: 1.5707963267948966}
    - {a: -0.425, d: 0, alpha: 0}
    - {a: -0.3922, d: 0, alpha: 0}
    - {a: 0, d: 0.1333, alpha: 1.5707963267948966}
    - {a: 0, d: 0.0997, alpha: -1.5707963267948966}
    - {a: 0, d: 0.0996, alpha: 0}
links:                                 # mass (kg), com (m) in the classic link frame, inertia about the com
  - {mass: 3.761, com: [0, -0.02561, 0.00193], inertia: [0.003761, 0, 0, 0.003761, 0, 0.003761]}
  - {mass: 8.058, com: [0.2125, 0, 0.11336], inertia: [0.008058, 0, 0, 0.008058, 0, 0.008058]}
  - {mass: 2.846, com: [0.15, 0.0, 0.0265], inertia: [0.002846, 0, 0, 0.002846, 0, 0.002846]}
  - {mass: 1.37, com: [0, -0.0018, 0.01634], inertia: [0.00137, 0, 0, 0.00137, 0, 0.00137]}
  - {mass: 1.3, com: [0, 0.0018, 0.01634], inertia: [0.0013, 0, 0, 0.0013, 0, 0.0013]}
  - {mass: 0.365, com: [0, 0, -0.001159], inertia: [0.000365, 0, 0, 0.000365, 0, 0.000365]}
nominal_relative_variance: 0.1
viscous: [0, 0, 0, 0, 0, 0]
# Armature (rotor inertia × gear ratio², on B's diagonal): UR publishes none;
# hosmo's assumption for harmonic drives of ratio 101, size 3 and size 1.
armature: [0.4, 0.4, 0.4, 0.1, 0.1, 0.1]   # kg·m²
