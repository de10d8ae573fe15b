<?xml version="1.0"?>
<!-- A two-link planar arm with a flexible forearm under joint torques, for
     `flexcrank mechanism`: periodic torque tables by time (period 1 s) on
     the shoulder and the elbow, joint damping, gravity. Upper arm 0.5 m,
     2 kg, rigid; forearm a 0.4 m aluminium-like strip of 1 kg
     (E 7e9 Pa, 2500 kg/m^3, 1e-3 m^2, I 2e-9 m^4: first bending mode near
     40 rad/s), a corotational beam of 4 elements with light damping.
     Elements: docs/mechanism_file.md. -->
<robot name="two_link_arm_flexible">
  <link name="base"/>
  <gravity g="9.81" direction="0 -1 0"/>

  <link name="upper_arm">
    <inertial>
      <origin xyz="0.25 0 0"/>
      <mass value="2"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0.041666666666666664"/>
    </inertial>
  </link>
  <joint name="shoulder" type="continuous">
    <parent link="base"/>
    <child link="upper_arm"/>
    <axis xyz="0 0 1"/>
    <dynamics damping="0.5"/>
    <effort_table by="time" period="1" time="0 0.25 0.5 0.75" effort="12 4 -8 4"/>
  </joint>

  <link name="forearm">
    <flexible length="0.4" elements="4" youngs_modulus="7e9" density="2500" area="1e-3"
              second_moment="2e-9" rayleigh_beta="1e-4"/>
  </link>
  <joint name="elbow" type="continuous">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0.5 0 0"/>
    <axis xyz="0 0 1"/>
    <dynamics damping="0.1"/>
    <effort_table by="time" period="1" time="0 0.5" effort="2 -2"/>
  </joint>
</robot>
