<?xml version="1.0"?>
<!-- A QoS profile file that Fast DDS rejects as a whole. -->
<!-- expect: ../profiles/broken-qos.xml:10:9: error: Fast DDS rejected the QoS profile file '../profiles/broken-qos.xml' (named at ...profile_file_rejected.xml:6:13); a single bad profile makes it drop the whole file: Invalid element found... -->
<deployment domain="98" time_mode="lockstep">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <profiles file="../profiles/broken-qos.xml"/>
  <plugin library="singularis_test_toys"/>
  <topic name="state" type="JointState"/>
  <topic name="cmd" type="JointTorqueCommand"/>
  <process name="p">
    <component type="toy_counter" name="counter">
      <trigger period="0.01"/>
      <output port="out" topic="state" qos="rt_state"/>
    </component>
  </process>
</deployment>
