<?xml version="1.0"?>
<!-- Parameter values out of range. -->
<!-- expect: parameter_out_of_range.xml:13:25: error: component 'counter' parameter 'dof': int value 13 is out of range [1, 12] -->
<!-- expect: parameter_out_of_range.xml:18:26: error: component 'scale' parameter 'gain': double value 12.5 is out of range [-10, 10] -->
<deployment domain="98" time_mode="lockstep">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <plugin library="singularis_test_toys"/>
  <topic name="state" type="JointState"/>
  <topic name="cmd" type="JointTorqueCommand"/>
  <process name="p">
    <component type="toy_counter" name="counter">
      <trigger period="0.01"/>
      <param name="dof" value="13"/>
      <output port="out" topic="state" qos="rt_state"/>
    </component>
    <component type="toy_scale" name="scale">
      <trigger inputs="in"/>
      <param name="gain" value="12.5"/>
      <input port="in" topic="state" qos="rt_state"/>
      <output port="out" topic="cmd" qos="rt_command"/>
    </component>
  </process>
</deployment>
