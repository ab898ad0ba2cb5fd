<?xml version="1.0"?>
<!-- A writer deadline of 10 ms and a reader deadline of 1 ms. -->
<!-- expect: qos_deadline.xml:17:38: error: component 'scale' port 'in': QoS would not match on topic 'state': deadline: the writer's deadline period (0.01 s) is longer than the reader's (0.001 s) (reader profile 'fast_deadline'; writer:... -->
<deployment domain="98" time_mode="lockstep">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <profiles file="../profiles/test-qos.xml"/>
  <plugin library="singularis_test_toys"/>
  <topic name="state" type="JointState"/>
  <topic name="cmd" type="JointTorqueCommand"/>
  <process name="p">
    <component type="toy_counter" name="counter">
      <trigger period="0.01"/>
      <output port="out" topic="state" qos="slow_deadline"/>
    </component>
    <component type="toy_scale" name="scale">
      <trigger inputs="in"/>
      <input port="in" topic="state" qos="fast_deadline"/>
      <output port="out" topic="cmd" qos="rt_command"/>
    </component>
  </process>
</deployment>
