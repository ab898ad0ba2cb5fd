<?xml version="1.0"?>
<!-- A component name and a process name used twice. -->
<!-- expect: duplicate_names.xml:16:3: error: process 'p' declared twice (first at ...duplicate_names.xml:10:3) -->
<!-- expect: duplicate_names.xml:17:5: error: component 'counter': component name used twice in the deployment (first at ...duplicate_names.xml:11:5) -->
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
  </process>
  <process name="p">
    <component type="toy_scale" name="counter">
      <trigger inputs="in"/>
      <input port="in" topic="state" qos="rt_state"/>
      <output port="out" topic="cmd" qos="rt_state"/>
    </component>
  </process>
</deployment>
