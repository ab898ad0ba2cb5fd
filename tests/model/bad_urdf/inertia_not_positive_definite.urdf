<?xml version="1.0"?>
<!-- an off-diagonal entry larger than the diagonal: not positive definite -->
<!-- expect: inertia_not_positive_definite.urdf:10: link 'upper': <inertia> (ixx 0.01, ixy 0.03, ixz 0, iyy 0.02, iyz 0, izz 0.025) is not positive definite (principal moments -0.0154138, 0.025, 0.0454138 kg m^2): expected every principal moment > 0 -->
<robot name="bad">
  <link name="base"/>
  <link name="upper">
    <inertial>
      <origin xyz="0 0 0.1"/>
      <mass value="1"/>
      <inertia ixx="0.01" ixy="0.03" ixz="0" iyy="0.02" iyz="0" izz="0.025"/>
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
