<?xml version="1.0"?>
<!-- a joint 100 m from its parent -->
<!-- expect: joint_origin_too_far.urdf:23: joint 'elbow': <origin> xyz '0 0 100': an offset of 100 m, expected at most 10 m in each coordinate (no arm link is that long) -->
<robot name="bad">
  <link name="base"/>
  <link name="upper">
    <inertial>
      <origin xyz="0 0 0.1"/>
      <mass value="2"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.025"/>
    </inertial>
  </link>
  <link name="lower"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="upper"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="2"/>
  </joint>
  <joint name="elbow" type="fixed">
    <parent link="upper"/>
    <child link="lower"/>
    <origin xyz="0 0 100"/>
  </joint>
</robot>
