<?xml version="1.0"?>
<!-- A binding without its QoS profile name. -->
<!-- expect: missing_attribute.xml:12:7: error: component 'counter' port 'out': Element 'output': The attribute 'qos' is required but missing. -->
<deployment domain="98" time_mode="lockstep">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <plugin library="singularis_test_toys"/>
  <topic name="state" type="JointState"/>
  <topic name="cmd" type="JointTorqueCommand"/>
  <process name="p">
    <component type="toy_counter" name="counter">
      <trigger period="0.01"/>
      <output port="out" topic="state"/>
    </component>
  </process>
</deployment>
