<?xml version="1.0"?>
<!-- A QoS profile file that is a device: refused before anything is read (it would never end). -->
<!-- expect: profile_file_device.xml:6:13: error: QoS profile file '/dev/zero' is not a regular file (resolved to /dev/zero) -->
<deployment domain="98" time_mode="lockstep">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <profiles file="/dev/zero"/>
  <plugin library="singularis_test_toys"/>
  <topic name="state" type="JointState"/>
  <topic name="cmd" type="JointTorqueCommand"/>
  <process name="p">
    <component type="toy_counter" name="counter">
      <trigger period="0.01"/>
      <output port="out" topic="state" qos="rt_state"/>
    </component>
  </process>
</deployment>
