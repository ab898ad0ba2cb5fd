<?xml version="1.0"?>
<!-- a link of 1e30 kg (ODE aborted the process on it) -->
<!-- expect: mass_too_large.urdf:9: link 'upper': <mass> value 1e30: expected a link mass in [0.001, 10000] kg (no arm link is lighter than a gram or heavier than 10 t) -->
<robot name="bad">
  <link name="base"/>
  <link name="upper">
    <inertial>
      <origin xyz="0 0 0.1"/>
      <mass value="1e30"/>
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
    <origin xyz="0 0 0.2"/>
  </joint>
</robot>
