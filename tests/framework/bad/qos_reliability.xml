<?xml version="1.0"?>
<!-- A best-effort writer and a reliable reader on one topic. -->
<!-- expect: qos_reliability.xml:17:38: error: component 'scale' port 'in': QoS would not match on topic 'state': reliability: the reader requests RELIABLE but the writer offers BEST_EFFORT (reader profile 'lockstep'; writer: component... -->
<deployment domain="98" time_mode="lockstep">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <profiles file="../profiles/test-qos.xml"/>
  <plugin library="singularis_test_toys"/>
  <topic name="state" type="JointState"/>
  <topic name="cmd" type="JointTorqueCommand"/>
  <process name="p">
    <component type="toy_counter" name="counter">
      <trigger period="0.01"/>
      <output port="out" topic="state" qos="rt_state"/>
    </component>
    <component type="toy_scale" name="scale">
      <trigger inputs="in"/>
      <input port="in" topic="state" qos="lockstep"/>
      <output port="out" topic="cmd" qos="rt_command"/>
    </component>
  </process>
</deployment>
