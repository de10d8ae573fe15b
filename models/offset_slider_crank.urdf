<?xml version="1.0"?>
<!-- An offset slider-crank under gravity, for `flexcrank mechanism`: crank
     r = 0.05 m at 50 rad/s, rod l = 0.2 m, a 0.5 kg piston whose pin moves
     on the line y = e = 0.02 m. Drawn at crank angle 0, closed:
     x_B = r + sqrt(l^2 - e^2), the rod's angle atan2(e, sqrt(l^2 - e^2)).
     Elements: docs/mechanism_file.md. -->
<robot name="offset_slider_crank">
  <link name="world"/>
  <gravity g="9.81" direction="0 -1 0"/>

  <link name="crank">
    <inertial>
      <origin xyz="0.025 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="8.333333333333333e-05"/>
    </inertial>
  </link>
  <joint name="crank_drive" type="continuous">
    <parent link="world"/>
    <child link="crank"/>
    <axis xyz="0 0 1"/>
    <drive speed="50"/>
  </joint>

  <link name="rod">
    <inertial>
      <origin xyz="0.1 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0.002"/>
    </inertial>
  </link>
  <joint name="crank_pin" type="continuous">
    <parent link="crank"/>
    <child link="rod"/>
    <origin xyz="0.05 0 0" rpy="0 0 0.10016742116155979"/>
    <axis xyz="0 0 1"/>
  </joint>

  <link name="piston">
    <inertial>
      <mass value="0.5"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <joint name="piston_guide" type="prismatic">
    <parent link="world"/>
    <child link="piston"/>
    <origin xyz="0.248997487421324 0.02 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.2" upper="0.01" effort="0" velocity="0"/>
  </joint>

  <!-- The gudgeon pin: the rod's end B on the piston. -->
  <loop_joint name="gudgeon_pin" type="pin" link1="piston" point1="0 0" link2="rod" point2="0.2 0"/>
</robot>
