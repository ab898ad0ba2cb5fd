<?xml version="1.0"?>
<!-- Attribute values the schema refuses: a negative period, an unknown time mode. -->
<!-- expect: bad_attribute_value.xml:5:25: error: Element 'deployment', attribute 'time_mode': [facet 'enumeration'] The value 'fast' is not an element of the set {'lockstep', 'realtime'}. -->
<!-- expect: bad_attribute_value.xml:12:16: error: component 'counter': Element 'trigger', attribute 'period': [facet 'minExclusive'] The value '-0.01' must be greater than '0'. -->
<deployment domain="98" time_mode="fast">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <plugin library="singularis_test_toys"/>
  <topic name="state" type="JointState"/>
  <topic name="cmd" type="JointTorqueCommand"/>
  <process name="p">
    <component type="toy_counter" name="counter">
      <trigger period="-0.01"/>
      <output port="out" topic="state" qos="rt_state"/>
    </component>
  </process>
</deployment>
