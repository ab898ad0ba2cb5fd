<?xml version="1.0"?>
<!-- Not well-formed: an element is not closed. -->
<!-- expect: malformed.xml:13:17: error: Opening and ending tag mismatch: trigger line 11 and component -->
<deployment domain="98" time_mode="lockstep">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <plugin library="singularis_test_toys"/>
  <topic name="state" type="JointState"/>
  <topic name="cmd" type="JointTorqueCommand"/>
  <process name="p">
    <component type="toy_counter" name="counter">
      <trigger period="0.01">
      <output port="out" topic="state" qos="rt_state"/>
    </component>
  </process>
</deployment>
