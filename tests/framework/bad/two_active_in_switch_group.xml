<?xml version="1.0"?>
<!-- A switchable set of command writers with two of them active. -->
<!-- expect: two_active_in_switch_group.xml:19:5: error: component 'scale_b' port 'out': two active writers on command topic 'cmd' in switch group 'controllers' (component 'scale_a' is active too); declare all but one state="inactive" -->
<deployment domain="98" time_mode="lockstep">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <plugin library="singularis_test_toys"/>
  <topic name="state" type="JointState"/>
  <topic name="cmd" type="JointTorqueCommand"/>
  <process name="p">
    <component type="toy_counter" name="counter">
      <trigger period="0.01"/>
      <output port="out" topic="state" qos="rt_state"/>
    </component>
    <component type="toy_scale" name="scale_a" group="controllers">
      <trigger inputs="in"/>
      <input port="in" topic="state" qos="rt_state"/>
      <output port="out" topic="cmd" qos="rt_command"/>
    </component>
    <component type="toy_scale" name="scale_b" group="controllers">
      <trigger inputs="in"/>
      <input port="in" topic="state" qos="rt_state"/>
      <output port="out" topic="cmd" qos="rt_command"/>
    </component>
  </process>
</deployment>
