<?xml version="1.0"?>
<!-- A switch group whose members run in two processes: the switch is decided by one process's runtime. -->
<!-- expect: switch_group_spans_processes.xml:21:5: error: component 'scale_b': switch group 'controllers' spans processes 'p' and 'q' (component 'scale_a' at ...switch_group_spans_processes.xml:14:5); the members of a switch group must run in one process, whose runtime switches them -->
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
    <component type="toy_scale" name="scale_a" group="controllers">
      <trigger inputs="in"/>
      <input port="in" topic="state" qos="rt_state"/>
      <output port="out" topic="cmd" qos="rt_command"/>
    </component>
  </process>
  <process name="q">
    <component type="toy_scale" name="scale_b" group="controllers" state="inactive">
      <trigger inputs="in"/>
      <input port="in" topic="state" qos="rt_state"/>
      <output port="out" topic="cmd" qos="rt_command"/>
    </component>
  </process>
</deployment>
