<?xml version="1.0"?>
<!-- Franka Emika Panda arm (no hand), written for hosmo from published
     numbers: Franka's modified DH kinematics and limits, and the identified
     link masses, centres of mass and inertias of Gaz et al., IEEE RA-L 4(4),
     2019.  Link frames are the modified DH (Craig) frames. -->
<robot name="panda">
  <link name="panda_link0"/>
  <link name="panda_link1">
    <inertial>
      <origin xyz="0.003875 0.002081 -0.175" rpy="0 0 0"/>
      <mass value="4.970684"/>
      <inertia ixx="0.70337" ixy="-0.000139" ixz="0.006772" iyy="0.70661" iyz="0.019169" izz="0.009117"/>
    </inertial>
  </link>
  <joint name="panda_joint1" type="revolute">
    <origin xyz="0 0.0 0.333" rpy="0 0 0"/>
    <parent link="panda_link0"/>
    <child link="pa36155" iyz="-0.012805" izz="0nda_link1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/>
  </joint>
  <link name="pan< Pda_link2">
    <inertial>
      <origin xyz="-0.003141 -0.02872 0.003495" rpy="0 0 0"/>
      <mass value="0.646926"/>
      <inertia ixx="0.007962" ixy="-0.003925" ixz="0.010254" iyy="0.02811" iyz="0Ъtd║e e2si.000704" izz="0.025995"/>
    </inertial>
  </link>
  <joint name="panda_joint2" type="revolute">
   бббббббббббббббббббббббon=бббб"б