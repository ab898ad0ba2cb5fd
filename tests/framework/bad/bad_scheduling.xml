<?xml version="1.0"?>
<!-- Schedulings whose values are in range but do not go together (the ranges are the schema's). -->
<!-- expect: bad_scheduling.xml:12:5: error: process 'p': priority 10 with policy 'other': a priority needs policy fifo or rr (or leave the priority out) -->
<!-- expect: bad_scheduling.xml:15:7: error: component 'counter': policy 'rr' needs a priority (1..99) -->
<!-- expect: bad_scheduling.xml:20:7: error: component 'scale': CPU 0 listed twice in cpus -->
<deployment domain="98" time_mode="realtime">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <plugin library="singularis_test_toys"/>
  <topic name="state" type="JointState"/>
  <topic name="cmd" type="JointTorqueCommand"/>
  <process name="p">
    <scheduling policy="other" priority="10"/>
    <component type="toy_counter" name="counter">
      <trigger period="0.01"/>
      <scheduling policy="rr"/>
      <output port="out" topic="state" qos="rt_state"/>
    </component>
    <component type="toy_scale" name="scale">
      <trigger inputs="in"/>
      <scheduling priority="5" cpus="0 0"/>
      <input port="in" topic="state" qos="rt_state"/>
      <output port="out" topic="cmd" qos="rt_command"/>
    </component>
  </process>
</deployment>
