<?xml version="1.0"?>
<!-- The lockstep loop over two processes (two DDS participants). -->
<deployment name="split" domain="90" time_mode="lockstep" match_timeout="20">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <topic name="state" type="JointState"/>
  <topic name="ref" type="TaskReference"/>
  <topic name="cmd" type="JointTorqueCommand" command="true"/>
  <process name="plant_side" participant_profile="singularis_participant">
    <component type="test_plant" name="plant">
      <trigger inputs="cmd"/>
      <param name="cycles" value="300"/>
      <input port="cmd" topic="cmd" qos="lockstep_command"/>
      <output port="state" topic="state" qos="lockstep"/>
    </component>
    <component type="test_reference" name="reference">
      <trigger inputs="state"/>
      <input port="state" topic="state" qos="lockstep"/>
      <output port="ref" topic="ref" qos="lockstep"/>
    </component>
  </process>
  <process name="control_side" participant_profile="singularis_participant">
    <component type="test_controller" name="controller">
      <trigger inputs="state ref"/>
      <param name="kp" value="20"/>
      <input port="state" topic="state" qos="lockstep"/>
      <input port="ref" topic="ref" qos="lockstep"/>
      <output port="cmd" topic="cmd" qos="lockstep_command"/>
    </component>
  </process>
</deployment>
