<?xml version="1.0"?>
<!-- A profile forcing data-sharing with dynamic history memory. -->
<!-- expect: qos_data_sharing_dynamic.xml:13:40: error: component 'counter' port 'out': QoS profile 'forced_sharing_dynamic' forces data-sharing (ON), which needs historyMemoryPolicy PREALLOCATED or PREALLOCATED_WITH_REALLOC -->
<deployment domain="98" time_mode="lockstep">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <profiles file="../profiles/test-qos.xml"/>
  <plugin library="singularis_test_toys"/>
  <topic name="state" type="JointState"/>
  <topic name="cmd" type="JointTorqueCommand"/>
  <process name="p">
    <component type="toy_counter" name="counter">
      <trigger period="0.01"/>
      <output port="out" topic="state" qos="forced_sharing_dynamic"/>
    </component>
    <component type="toy_scale" name="scale">
      <trigger inputs="in"/>
      <input port="in" topic="state" qos="rt_state"/>
      <output port="out" topic="cmd" qos="rt_command"/>
    </component>
  </process>
</deployment>
