<?xml version="1.0"?>
<!-- A deployment of a plugin type only: probe_source writes ProbeSample (a type of the test plugin
     singularis_test_probe, from its own IDL) at 100 Hz, 100 samples. tests/plugin_types records
     it with deploy record, replays the recording into probe-check.xml and decodes both files
     with tools/mcap-check. -->
<deployment name="probe" domain="0" time_mode="realtime" match_timeout="10">
  <profiles file="../../deploy/profiles/singularis-qos.xml"/>
  <plugin library="singularis_test_probe"/>
  <topic name="probe" type="ProbeSample"/>
  <process name="main" participant_profile="singularis_participant">
    <component type="probe_source" name="source">
      <trigger period="0.01"/>
      <param name="count" value="100"/>
      <output port="out" topic="probe" qos="event"/>
    </component>
  </process>
</deployment>
