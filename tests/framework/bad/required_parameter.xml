<?xml version="1.0"?>
<!-- A required parameter left unset. -->
<!-- expect: required_parameter.xml:19:5: error: component 'logger' parameter 'tag': required string parameter is not set (a label for the log) -->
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
      <input port="in" topic="state" qos="rt_state"/>
      <output port="out" topic="cmd" qos="rt_command"/>
    </component>
    <component type="toy_logger" name="logger">
      <trigger inputs="in"/>
      <input port="in" topic="cmd" qos="rt_command"/>
    </component>
  </process>
</deployment>
