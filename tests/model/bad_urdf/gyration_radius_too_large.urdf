<?xml version="1.0"?>
<!-- moments of a body 100 m across on 2 kg -->
<!-- expect: gyration_radius_too_large.urdf:10: link 'upper': <inertia> (ixx 2e4, ixy 0, ixz 0, iyy 2e4, iyz 0, izz 2e4) with mass 2 kg: radii of gyration 100 to 100 m (principal moments 20000, 20000, 20000 kg m^2), expected each in [0.0001, 10] m: moments at most m * 100 m^2, at least m * 1e-8 m^2 -->
<robot name="bad">
  <link name="base"/>
  <link name="upper">
    <inertial>
      <origin xyz="0 0 0.1"/>
      <mass value="2"/>
      <inertia ixx="2e4" ixy="0" ixz="0" iyy="2e4" iyz="0" izz="2e4"/>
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
