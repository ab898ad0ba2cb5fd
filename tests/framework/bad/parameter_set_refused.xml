<?xml version="1.0"?>
<!-- Values each in range, refused together by the component's own check (checkParameters), as
     configure would refuse them. -->
<!-- expect: parameter_set_refused.xml:17:26: error: component 'scale' parameter 'gain': 0 with mode 'negate', which would negate nothing (expected a gain != 0) -->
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
    <component type="toy_scale" name="scale">
      <trigger inputs="in"/>
      <param name="gain" value="0"/>
      <param name="mode" value="negate"/>
      <input port="in" topic="state" qos="rt_state"/>
      <output port="out" topic="cmd" qos="rt_command"/>
    </component>
  </process>
</deployment>
