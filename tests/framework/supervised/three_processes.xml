<?xml version="1.0"?>
<!-- Three processes of toy components (the plugin built in tests/framework/plugin), run by the
     process supervisor, one `singularis deploy` child per process (test_supervisor.cpp).
     The counter stops the run after `stop_after` cycles; `fail_in` makes the failer fail.
     stop_timeout 2 s: a process whose stop hangs (fail_in=cleanup) gives up after 2 s.
     Lease 1 s: these tests check who is named and how each process ends, not how fast (that is
     bench/faults/detection.py); at the default 0.25 s a clean run on the loaded CI machine once
     declared a healthy normal-priority peer failed. -->
<deployment name="supervised" domain="150" time_mode="realtime" match_timeout="20" stop_timeout="2">
  <profiles file="../../../deploy/profiles/singularis-qos.xml"/>
  <plugin library="singularis_test_toys"/>
  <topic name="state" type="JointState"/>
  <topic name="cmd" type="JointTorqueCommand" command="true"/>
  <topic name="nothing" type="JointState"/>
  <liveliness lease="1"/>
  <process name="source" participant_profile="singularis_participant">
    <component type="toy_counter" name="counter">
      <trigger period="0.002"/>
      <param name="dof" value="3"/>
      <param name="stop_after" value="200"/>
      <output port="out" topic="state" qos="lockstep"/>
    </component>
  </process>
  <process name="sink" participant_profile="singularis_participant">
    <component type="toy_scale" name="scale">
      <trigger inputs="in"/>
      <input port="in" topic="state" qos="lockstep"/>
      <output port="out" topic="cmd" qos="lockstep"/>
    </component>
    <component type="toy_logger" name="logger">
      <trigger inputs="in"/>
      <param name="tag" value="supervised"/>
      <input port="in" topic="cmd" qos="lockstep"/>
    </component>
  </process>
  <process name="failer" participant_profile="singularis_participant">
    <component type="toy_fail" name="fail">
      <trigger period="0.01"/>
      <param name="fail_in" value="none"/>
      <output port="out" topic="nothing" qos="lockstep"/>
    </component>
  </process>
</deployment>
