<?xml version="1.0"?>
<!-- A lockstep loop in one process, watched from beside it by a component triggered by the
     state and a second reference whose samples of cycles 100..149 are lost: the watcher cannot
     run those cycles, and must not stop at them either (its rings would hold cycles that can
     never complete). -->
<deployment name="lossy-watch" domain="90" time_mode="lockstep">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <topic name="state" type="JointState"/>
  <topic name="ref" type="TaskReference"/>
  <topic name="ref_lossy" type="TaskReference"/>
  <topic name="cmd" type="JointTorqueCommand" command="true"/>
  <process name="main" participant_profile="singularis_participant">
    <component type="test_plant" name="plant">
      <trigger inputs="cmd"/>
      <param name="cycles" value="500"/>
      <input port="cmd" topic="cmd" qos="lockstep_command"/>
      <output port="state" topic="state" qos="lockstep"/>
    </component>
    <component type="test_reference" name="reference">
      <trigger inputs="state"/>
      <input port="state" topic="state" qos="lockstep"/>
      <output port="ref" topic="ref" qos="lockstep"/>
    </component>
    <component type="test_reference" name="lossy_reference">
      <trigger inputs="state"/>
      <param name="drop_from" value="100"/>
      <param name="drop_count" value="50"/>
      <input port="state" topic="state" qos="lockstep"/>
      <output port="ref" topic="ref_lossy" qos="lockstep"/>
    </component>
    <component type="test_controller" name="controller">
      <trigger inputs="state ref"/>
      <input port="state" topic="state" qos="lockstep"/>
      <input port="ref" topic="ref" qos="lockstep"/>
      <output port="cmd" topic="cmd" qos="lockstep_command"/>
    </component>
    <component type="test_watch" name="watch">
      <trigger inputs="state ref"/>
      <input port="state" topic="state" qos="lockstep"/>
      <input port="ref" topic="ref_lossy" qos="lockstep"/>
    </component>
  </process>
</deployment>
