<?xml version="1.0"?>
<!-- Parameter values that do not parse: a number with a letter, a bool, an enum name. -->
<!-- expect: parameter_bad_text.xml:14:26: error: component 'counter' parameter 'step': double value '1o0' is not a number -->
<!-- expect: parameter_bad_text.xml:19:26: error: component 'scale' parameter 'mode': enum value 'double' is not one of scale|negate -->
<!-- expect: parameter_bad_text.xml:26:29: error: component 'logger' parameter 'verbose': bool value 'yes' is not a boolean (true, false, 1 or 0) -->
<deployment domain="98" time_mode="lockstep">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <plugin library="singularis_test_toys"/>
  <topic name="state" type="JointState"/>
  <topic name="cmd" type="JointTorqueCommand"/>
  <process name="p">
    <component type="toy_counter" name="counter">
      <trigger period="0.01"/>
      <param name="step" value="1o0"/>
      <output port="out" topic="state" qos="rt_state"/>
    </component>
    <component type="toy_scale" name="scale">
      <trigger inputs="in"/>
      <param name="mode" value="double"/>
      <input port="in" topic="state" qos="rt_state"/>
      <output port="out" topic="cmd" qos="rt_command"/>
    </component>
    <component type="toy_logger" name="logger">
      <trigger inputs="in"/>
      <param name="tag" value="x"/>
      <param name="verbose" value="yes"/>
      <input port="in" topic="cmd" qos="rt_command"/>
    </component>
  </process>
</deployment>
