<?xml version="1.0"?>
<!-- A lockstep loop on the shared executor of process main, watched from beside it by a
     component triggered by the loop's state (written on the same thread) and a reference from
     process side that lags it by 200 cycles: the watcher falls 200 cycles behind its state
     input, 50 times its ring's depth, and must still run every cycle (the state then comes
     through a DDS reader with room for them, not by local delivery into the ring). -->
<deployment name="lagging-watch" domain="90" time_mode="lockstep" match_timeout="20">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <topic name="state" type="JointState"/>
  <topic name="ref" type="TaskReference"/>
  <topic name="ref_lagged" type="TaskReference"/>
  <topic name="cmd" type="JointTorqueCommand" command="true"/>
  <process name="main" participant_profile="singularis_participant" executor="shared">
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
    <component type="test_controller" name="controller">
      <trigger inputs="state ref"/>
      <input port="state" topic="state" qos="lockstep"/>
      <input port="ref" topic="ref" qos="lockstep"/>
      <output port="cmd" topic="cmd" qos="lockstep_command"/>
    </component>
    <component type="test_watch" name="watch">
      <trigger inputs="state ref"/>
      <input port="state" topic="state" qos="lockstep_observer"/>
      <input port="ref" topic="ref_lagged" qos="lockstep_observer"/>
    </component>
  </process>
  <process name="side" participant_profile="singularis_participant">
    <component type="test_reference" name="lagged">
      <trigger inputs="state"/>
      <param name="lag" value="200"/>
      <input port="state" topic="state" qos="lockstep"/>
      <output port="ref" topic="ref_lagged" qos="lockstep"/>
    </component>
  </process>
</deployment>
