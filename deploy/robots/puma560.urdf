<?xml version="1.0"?>
<!-- PUMA 560, Corke's standard-DH model (Robotics Toolbox mdl_puma560), base frame at the shoulder.
     Source of every number: shared/reference/puma560.md. SI units, angles in radians.

     Frames. link<i> is the body moved by joint<i>; its frame is standard-DH frame i-1 turned by
     q_i about its z axis (URDF places a joint frame on its axis). The origin of joint<i+1> is the
     fixed DH transform Tz(d_i) Tx(a_i) Rx(alpha_i), so DH frame i = frame(link<i>) * origin(joint<i+1>)
     and the fixed link "flange" is DH frame 6, the wrist centre (no tool offset).
     Each <inertial> origin is the centre of mass with rpy = (alpha_i, 0, 0), so the inertia tensor
     is written in DH frame i axes, exactly as the reference table gives it.

     Link 1: the toolbox gives mass 0 and Ixx = Izz = 0. Link 1 only turns about its own principal
     axis (y1 = z0) and its centre of mass lies on that fixed axis, so its mass, Ixx and Izz have
     no effect on any joint torque; a physics engine cannot simulate a massless body, so we give
     it mass 1 kg and Ixx = Izz = 0.2 kg m^2 (tests check A, b, g against the toolbox values).

     Motors: one <transmission> per joint, read as Drake reads them (drake:gear_ratio,
     drake:rotor_inertia; armature = G^2 Jm on the joint). Motor-side friction in the
     singularis: namespace: viscous B (N m s/rad) and Coulomb Tc+/Tc- (N m); on the joint side
     tau_f = -|G| (B |G| qd + Tc(sign qd)). Velocity limits are not in the reference: 8 rad/s is
     an upper bound used only for reporting. -->
<robot name="puma560" xmlns:drake="http://drake.mit.edu" xmlns:singularis="https://singularis.dev/urdf">
  <link name="base_link"/>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.2" ixy="0" ixz="0" iyy="0.35" iyz="0" izz="0.2"/>
    </inertial>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.792526803190927" upper="2.792526803190927" effort="97.6" velocity="8"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.068 0.006 0.2275" rpy="0 0 0"/>
      <mass value="17.4"/>
      <inertia ixx="0.13" ixy="0" ixz="0" iyy="0.524" iyz="0" izz="0.539"/>
    </inertial>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.7853981633974483" upper="3.9269908169872414" effort="186.4" velocity="8"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0 0.07 0.16415" rpy="-1.5707963267948966 0 0"/>
      <mass value="4.8"/>
      <inertia ixx="0.066" ixy="0" ixz="0" iyy="0.086" iyz="0" izz="0.0125"/>
    </inertial>
    <!-- The reference's link 3 moments violate the triangle inequality (0.086 > 0.066 + 0.0125, by
         9 %): no rigid body has them. They are kept, because every dynamics figure is checked
         against the toolbox with them; the model library refuses such an inertia unless waived. -->
    <singularis:triangle_inequality_waived reason="Corke's published link 3 inertia, kept for the toolbox comparisons"/>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.4318 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.9269908169872414" upper="0.7853981633974483" effort="89.4" velocity="8"/>
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="0 0 0.4508" rpy="1.5707963267948966 0 0"/>
      <mass value="0.82"/>
      <inertia ixx="0.0018" ixy="0" ixz="0" iyy="0.0013" iyz="0" izz="0.0018"/>
    </inertial>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.0203 0 0.15005" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.9198621771937625" upper="2.9670597283903604" effort="24.2" velocity="8"/>
  </joint>
  <link name="link5">
    <inertial>
      <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
      <mass value="0.34"/>
      <inertia ixx="0.0003" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0003"/>
    </inertial>
  </link>
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 0.4318" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7453292519943295" upper="1.7453292519943295" effort="20.1" velocity="8"/>
  </joint>
  <link name="link6">
    <inertial>
      <origin xyz="0 0 0.032" rpy="0 0 0"/>
      <mass value="0.09"/>
      <inertia ixx="0.00015" ixy="0" ixz="0" iyy="0.00015" iyz="0" izz="4e-05"/>
    </inertial>
  </link>
  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.642575810304916" upper="4.642575810304916" effort="21.3" velocity="8"/>
  </joint>
  <link name="flange"/>
  <joint name="flange_joint" type="fixed">
    <parent link="link6"/>
    <child link="flange"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <transmission name="transmission1">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="joint1">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="motor1">
      <mechanicalReduction>-62.6111</mechanicalReduction>
      <drake:gear_ratio value="-62.6111"/>
      <drake:rotor_inertia value="0.0002"/>
      <singularis:viscous_friction value="0.00148"/>
      <singularis:coulomb_friction positive="0.395" negative="-0.435"/>
    </actuator>
  </transmission>
  <transmission name="transmission2">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="joint2">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="motor2">
      <mechanicalReduction>107.815</mechanicalReduction>
      <drake:gear_ratio value="107.815"/>
      <drake:rotor_inertia value="0.0002"/>
      <singularis:viscous_friction value="0.000817"/>
      <singularis:coulomb_friction positive="0.126" negative="-0.071"/>
    </actuator>
  </transmission>
  <transmission name="transmission3">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="joint3">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="motor3">
      <mechanicalReduction>-53.7063</mechanicalReduction>
      <drake:gear_ratio value="-53.7063"/>
      <drake:rotor_inertia value="0.0002"/>
      <singularis:viscous_friction value="0.00138"/>
      <singularis:coulomb_friction positive="0.132" negative="-0.105"/>
    </actuator>
  </transmission>
  <transmission name="transmission4">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="joint4">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="motor4">
      <mechanicalReduction>76.0364</mechanicalReduction>
      <drake:gear_ratio value="76.0364"/>
      <drake:rotor_inertia value="3.3e-05"/>
      <singularis:viscous_friction value="7.12e-05"/>
      <singularis:coulomb_friction positive="0.0112" negative="-0.0169"/>
    </actuator>
  </transmission>
  <transmission name="transmission5">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="joint5">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="motor5">
      <mechanicalReduction>71.923</mechanicalReduction>
      <drake:gear_ratio value="71.923"/>
      <drake:rotor_inertia value="3.3e-05"/>
      <singularis:viscous_friction value="8.26e-05"/>
      <singularis:coulomb_friction positive="0.00926" negative="-0.0145"/>
    </actuator>
  </transmission>
  <transmission name="transmission6">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="joint6">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="motor6">
      <mechanicalReduction>76.686</mechanicalReduction>
      <drake:gear_ratio value="76.686"/>
      <drake:rotor_inertia value="3.3e-05"/>
      <singularis:viscous_friction value="3.67e-05"/>
      <singularis:coulomb_friction positive="0.00396" negative="-0.0105"/>
    </actuator>
  </transmission>
</robot>
