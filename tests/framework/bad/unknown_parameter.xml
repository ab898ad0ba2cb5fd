<?xml version="1.0"?>
<!-- A parameter the component type does not declare. -->
<!-- expect: unknown_parameter.xml:12:7: error: component 'counter' parameter 'dofs': unknown parameter of type 'toy_counter'; its parameters: dof (int, default 6), step (double, default 1), stop_after (int, default 0) -->
<deployment domain="98" time_mode="lockstep">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <plugin library="singularis_test_toys"/>
  <topic name="state" type="JointState"/>
  <topic name="cmd" type="JointTorqueCommand"/>
  <process name="p">
    <component type="toy_counter" name="counter">
      <trigger period="0.01"/>
      <param name="dofs" value="3"/>
      <output port="out" topic="state" qos="rt_state"/>
    </component>
  </process>
</deployment>
