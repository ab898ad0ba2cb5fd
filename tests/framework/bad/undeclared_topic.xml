<?xml version="1.0"?>
<!-- A binding to a topic the deployment does not declare, and a topic of an unknown type. -->
<!-- expect: undeclared_topic.xml:9:3: error: topic 'cmd': unknown type 'JointTorqueComand'; known types: ComponentStatus, SwitchRequest, SwitchReply, LoadRequest, LoadReply, ProcessState, TypeDescription, JointState, JointTorqueCommand, ModelState, RegionState, TaskReference, CommandAudit -->
<!-- expect: undeclared_topic.xml:13:26: error: component 'counter' port 'out': topic 'states' is not declared; declared topics: state, cmd -->
<deployment domain="98" time_mode="lockstep">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <plugin library="singularis_test_toys"/>
  <topic name="state" type="JointState"/>
  <topic name="cmd" type="JointTorqueComand"/>
  <process name="p">
    <component type="toy_counter" name="counter">
      <trigger period="0.01"/>
      <output port="out" topic="states" qos="rt_state"/>
    </component>
  </process>
</deployment>
