<?xml version="1.0"?>
<!-- A volatile writer and a transient-local reader. -->
<!-- expect: qos_durability.xml:17:38: error: component 'scale' port 'in': QoS would not match on topic 'state': durability: the reader requests TRANSIENT_LOCAL but the writer offers VOLATILE (reader profile 'transient_local'; writer:... -->
<deployment domain="98" time_mode="lockstep">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <profiles file="../profiles/test-qos.xml"/>
  <plugin library="singularis_test_toys"/>
  <topic name="state" type="JointState"/>
  <topic name="cmd" type="JointTorqueCommand"/>
  <process name="p">
    <component type="toy_counter" name="counter">
      <trigger period="0.01"/>
      <output port="out" topic="state" qos="lockstep"/>
    </component>
    <component type="toy_scale" name="scale">
      <trigger inputs="in"/>
      <input port="in" topic="state" qos="transient_local"/>
      <output port="out" topic="cmd" qos="rt_command"/>
    </component>
  </process>
</deployment>
