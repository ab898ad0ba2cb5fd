<?xml version="1.0"?>
<!-- A writer in partition A and a reader in the default partition. -->
<!-- expect: qos_partition.xml:17:38: error: component 'scale' port 'in': QoS would not match on topic 'state': partition: no common partition (writer: A, reader: (default)) (reader profile 'rt_state'; writer: component 'counter' port 'out'... -->
<deployment domain="98" time_mode="lockstep">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <profiles file="../profiles/test-qos.xml"/>
  <plugin library="singularis_test_toys"/>
  <topic name="state" type="JointState"/>
  <topic name="cmd" type="JointTorqueCommand"/>
  <process name="p">
    <component type="toy_counter" name="counter">
      <trigger period="0.01"/>
      <output port="out" topic="state" qos="partition_a"/>
    </component>
    <component type="toy_scale" name="scale">
      <trigger inputs="in"/>
      <input port="in" topic="state" qos="rt_state"/>
      <output port="out" topic="cmd" qos="rt_command"/>
    </component>
  </process>
</deployment>
