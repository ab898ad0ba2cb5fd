<?xml version="1.0"?>
<!-- An attribute the schema does not know, on a binding. -->
<!-- expect: unknown_attribute.xml:12:55: error: component 'counter' port 'out': Element 'output', attribute 'depth': The attribute 'depth' is not allowed. -->
<deployment domain="98" time_mode="lockstep">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <plugin library="singularis_test_toys"/>
  <topic name="state" type="JointState"/>
  <topic name="cmd" type="JointTorqueCommand"/>
  <process name="p">
    <component type="toy_counter" name="counter">
      <trigger period="0.01"/>
      <output port="out" topic="state" qos="rt_state" depth="4"/>
    </component>
  </process>
</deployment>
