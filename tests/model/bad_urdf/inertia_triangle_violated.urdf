<?xml version="1.0"?>
<!-- moments 0.01, 0.02, 0.04: 0.04 > 0.01 + 0.02, which no rigid body has -->
<!-- expect: inertia_triangle_violated.urdf:10: link 'upper': <inertia> (ixx 0.01, ixy 0, ixz 0, iyy 0.02, iyz 0, izz 0.04) violates the triangle inequality (principal moments 0.01, 0.02, 0.04 kg m^2: 0.04 > 0.01 + 0.02): no rigid body has these moments; expected each at most the sum of the other two -->
<robot name="bad">
  <link name="base"/>
  <link name="upper">
    <inertial>
      <origin xyz="0 0 0.1"/>
      <mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.04"/>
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
    <origin xyz="0 0 0.2"/>
  </joint>
</robot>
