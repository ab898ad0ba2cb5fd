<?xml version="1.0"?>
<!-- Re-running part of a graph on recorded data: kinematics and the region detector of
     deploy/wrist-crossing.xml, fed by `singularis replay` with the recorded joint_state (an
     external topic: no writer in the deployment). tests/record checks that the region states it
     publishes are the recorded ones. -->
<deployment name="replay-detector" domain="0" time_mode="lockstep" match_timeout="10">
  <profiles file="../../deploy/profiles/singularis-qos.xml"/>
  <plugin library="singularis_components"/>
  <param name="scenario" value="../../deploy/scenarios/wrist-crossing.xml"/>
  <topic name="joint_state" type="JointState" external="true"/>
  <topic name="model_state" type="ModelState"/>
  <topic name="region_state" type="RegionState"/>
  <process name="main" participant_profile="singularis_participant" executor="shared">
    <component type="kinematics" name="kinematics">
      <trigger inputs="state"/>
      <input port="state" topic="joint_state" qos="lockstep_observer"/>
      <output port="model" topic="model_state" qos="lockstep"/>
    </component>
    <component type="region_detector" name="regions">
      <trigger inputs="model"/>
      <input port="model" topic="model_state" qos="lockstep"/>
      <output port="regions" topic="region_state" qos="lockstep"/>
    </component>
  </process>
</deployment>
