<?xml version="1.0"?>
<!-- A two-link planar arm under gravity, for `flexcrank mechanism`: the
     shoulder turns at a prescribed 2 rad/s, the elbow is free (a driven
     double pendulum, a transient). Upper arm 0.5 m, 2 kg; forearm 0.4 m,
     1 kg; both uniform rods.
     Elements: docs/mechanism_file.md. -->
<robot name="two_link_arm">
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
    <drive speed="2"/>
  </joint>

  <link name="forearm">
    <inertial>
      <origin xyz="0.2 0 0"/>
      <mass value="1"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0.013333333333333334"/>
    </inertial>
  </link>
  <joint name="elbow" type="continuous">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0.5 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
</robot>
