<?xml version="1.0"?>
<!-- Names longer than the 63 characters the framework's messages carry (Common.idl NAME_LENGTH). -->
<!-- expect: name_too_long.xml:6:46: error: Element 'deployment', attribute 'name': [facet 'maxLength'] The value 'd123456789d123456789d123456789d123456789d123456789d123456789d123' has a length of '64'; this exceeds the allowed maximum length of '63'. -->
<!-- expect: name_too_long.xml:11:12: error: Element 'process', attribute 'name': [facet 'maxLength'] The value 'p123456789p123456789p123456789p123456789p123456789p123456789p123' has a length of '64'; this exceeds the allowed maximum length of '63'. -->
<!-- expect: name_too_long.xml:12:35: error: component 'c123456789c123456789c123456789c123456789c123456789c123456789c123': Element 'component', attribute 'name': [facet 'maxLength'] The value 'c123456789c123456789c123456789c123456789c123456789c123456789c123' has a length of '64'; this exceeds the allowed maximum length of '63'. -->
<deployment domain="98" time_mode="lockstep" name="d123456789d123456789d123456789d123456789d123456789d123456789d123">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <plugin library="singularis_test_toys"/>
  <topic name="state" type="JointState"/>
  <topic name="cmd" type="JointTorqueCommand"/>
  <process name="p123456789p123456789p123456789p123456789p123456789p123456789p123">
    <component type="toy_counter" name="c123456789c123456789c123456789c123456789c123456789c123456789c123">
      <trigger period="0.01"/>
      <output port="out" topic="state" qos="rt_state"/>
    </component>
  </process>
</deployment>
