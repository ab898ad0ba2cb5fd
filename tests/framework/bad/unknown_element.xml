<?xml version="1.0"?>
<!-- An element the schema does not know (a misspelt param). -->
<!-- expect: unknown_element.xml:12:7: error: component 'counter': Element 'parm': This element is not expected. Expected is one of ( scheduling, param, input, output ). -->
<deployment domain="98" time_mode="lockstep">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <plugin library="singularis_test_toys"/>
  <topic name="state" type="JointState"/>
  <topic name="cmd" type="JointTorqueCommand"/>
  <process name="p">
    <component type="toy_counter" name="counter">
      <trigger period="0.01"/>
      <parm name="dof" value="3"/>
      <output port="out" topic="state" qos="rt_state"/>
    </component>
  </process>
</deployment>
