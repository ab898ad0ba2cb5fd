<?xml version="1.0"?>
<!-- A QoS profile file that does not exist. -->
<!-- expect: profile_file_missing.xml:6:13: error: QoS profile file '../profiles/no-such-qos.xml' cannot be read (resolved to .../profiles/no-such-qos.xml) -->
<deployment domain="98" time_mode="lockstep">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <profiles file="../profiles/no-such-qos.xml"/>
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
