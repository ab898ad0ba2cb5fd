<?xml version="1.0"?>
<!-- Bindings of ports the component type does not have, or in the wrong direction. -->
<!-- expect: unknown_port.xml:13:7: error: component 'counter' port 'output': no such port in type 'toy_counter'; its ports: out (output JointState) -->
<!-- expect: unknown_port.xml:18:7: error: component 'scale' port 'out': is an output port but is bound with <input> -->
<deployment domain="98" time_mode="lockstep">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <plugin library="singularis_test_toys"/>
  <topic name="state" type="JointState"/>
  <topic name="cmd" type="JointTorqueCommand"/>
  <process name="p">
    <component type="toy_counter" name="counter">
      <trigger period="0.01"/>
      <output port="output" topic="state" qos="rt_state"/>
    </component>
    <component type="toy_scale" name="scale">
      <trigger inputs="in"/>
      <input port="in" topic="state" qos="rt_state"/>
      <input port="out" topic="cmd" qos="rt_command"/>
    </component>
  </process>
</deployment>
