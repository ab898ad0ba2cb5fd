<?xml version="1.0"?>
<!-- a joint whose parent is its child (urdfdom accepts it) -->
<!-- expect: self_parented_joint.urdf:14: joint 'shoulder': its parent and its child are the same link 'upper': a joint connects two links -->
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
    <parent link="upper"/>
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
