<?xml version="1.0"?>
<!-- A periodic source and a data-triggered sink in realtime mode, with status publication. -->
<deployment name="periodic" domain="90" time_mode="realtime">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <topic name="cmd" type="JointTorqueCommand" command="true"/>
  <status period="0.05" qos="status"/>
  <process name="main" participant_profile="singularis_participant">
    <component type="test_source" name="source">
      <trigger period="0.002"/>
      <output port="out" topic="cmd" qos="rt_command"/>
    </component>
    <component type="test_sink" name="sink">
      <trigger inputs="in"/>
      <param name="expect" value="100"/>
      <input port="in" topic="cmd" qos="rt_command"/>
    </component>
  </process>
</deployment>
