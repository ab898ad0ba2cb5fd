<?xml version="1.0"?>
<!-- A component type that no plugin provides. -->
<!-- expect: unknown_component_type.xml:10:16: error: component 'counter': unknown component type 'toy_countr'; known types: test_controller, test_plant, test_reference, test_sink, test_source, test_thrower, test_watch, toy_counter, toy_fail,... -->
<deployment domain="98" time_mode="lockstep">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <plugin library="singularis_test_toys"/>
  <topic name="state" type="JointState"/>
  <topic name="cmd" type="JointTorqueCommand"/>
  <process name="p">
    <component type="toy_countr" name="counter">
      <trigger period="0.01"/>
      <output port="out" topic="state" qos="rt_state"/>
    </component>
  </process>
</deployment>
