<?xml version="1.0"?>
<!-- A port bound to a topic of another type. -->
<!-- expect: port_topic_type_mismatch.xml:16:24: error: component 'scale' port 'in': bound to topic 'cmd' of type JointTorqueCommand, but the port's type is JointState -->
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
    <component type="toy_scale" name="scale">
      <trigger inputs="in"/>
      <input port="in" topic="cmd" qos="rt_command"/>
      <output port="out" topic="cmd" qos="rt_command"/>
    </component>
  </process>
</deployment>
